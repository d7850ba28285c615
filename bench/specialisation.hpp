// clshade-bench --specialisation: what scene-specialised kernels buy over the generic kernel on
// a few scene families, and what they cost to build or load (docs/PERFORMANCE.md, "Scene
// specialisation").
#pragma once

#include <string>

#include "options.hpp"

namespace clshade::bench {

// Runs the families in every mode of `opt` and prints the table, JSON or CSV on stdout; returns
// the exit code (1 when a row failed).
int run_specialisation(const Options& opt, const std::string& cmdline);

}  // namespace clshade::bench
