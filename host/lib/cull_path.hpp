// The culled shading path (docs/CULLING.md): the shaded samples in tile order, a light list per
// tile, the plain path over that order, and the results scattered back. It wraps the plain path
// (shade_path.hpp) and adds nothing to it but the lists.
#pragma once

#include <array>

#include "clshade/samples.hpp"
#include "clshade/shader.hpp"
#include "shade_path.hpp"
#include "validate.hpp"

namespace clshade {

// Culling can leave a light out only where some light is positional and, at T = 0, has a range.
bool culling_applies(const ShadeOptions& options, const LightModel& lights);

struct CulledCall {
  const PlainCall& plain;  // lists and tile size are filled in by shade_culled
  const Scene& scene;      // in the frame the kernels see (positions relative to the origin)
  const LightModel& lights;
  const ShadeOptions& options;
};

// Shades `samples` (validated; `mask` replaces their mask when not null) culled, into `out`.
// Masked-out and non-finite samples are not tiled: they get 0 and a light count of 0. Fills the
// culling statistics of `stats`.
PlainResult shade_culled(const CulledCall& call, const Samples& samples, const std::uint8_t* mask,
                         const SampleScan& scan, bool rebase, const std::array<double, 3>& origin,
                         const Outputs& out, ShadeStats& stats);

}  // namespace clshade
