// The main run's targets (docs/PERFORMANCE.md): clshade's rates against fixed figures, the
// scalar reference, the peers a user would write instead and the device's streaming bandwidth.
#pragma once

#include <vector>

#include "options.hpp"
#include "report.hpp"
#include "roofline.hpp"

namespace clshade::bench {

// Every target of the main run, in report order; a target is not measured (no value) where its
// rows are missing or failed, or where the run's scene is not the one it is stated for.
std::vector<Target> evaluate_targets(const std::vector<Result>& rows, const Options& opt,
                                     const Roofline& roof);

}  // namespace clshade::bench
