// The culled shading path (docs/CULLING.md): the shaded samples in tile order, a light list per
// tile, the plain path over that order, and the results scattered back. It wraps the plain path
// (shade_path.hpp) and adds nothing to it but the lists.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "clshade/samples.hpp"
#include "clshade/shader.hpp"
#include "cull.hpp"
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

// The shaded samples in tile order, as planar copies (rebased in double when asked; rounded
// through half with half storage, so that the tiles' boxes and cones hold what is shaded: the
// rounding is the same the second time).
struct TiledCopy {
  std::vector<float> planes[6];
  std::vector<std::uint32_t> materials;
  TiledSamples tiled() const {
    return TiledSamples{{planes[0].data(), planes[1].data(), planes[2].data()},
                        {planes[3].data(), planes[4].data(), planes[5].data()},
                        planes[0].size()};
  }
  Samples view() const {
    const std::size_t m = planes[0].size();
    Samples s;
    s.positions = Vec3Input::planar(planes[0].data(), planes[1].data(), planes[2].data(), m);
    s.normals = Vec3Input::planar(planes[3].data(), planes[4].data(), planes[5].data(), m);
    if (!materials.empty()) {
      s.material_u32 = materials.data();
      s.material_count = m;
    }
    return s;
  }
};

// Gathers `order`'s samples into a TiledCopy, on every host core.
TiledCopy gather(const Samples& samples, const std::vector<std::uint32_t>& order, bool rebase,
                 const std::array<double, 3>& origin, bool half_storage);

// Shades `samples` (validated; `mask` replaces their mask when not null) culled, into `out`.
// Masked-out and non-finite samples are not tiled: they get 0 and a light count of 0. Fills the
// culling statistics of `stats`.
PlainResult shade_culled(const CulledCall& call, const Samples& samples, const std::uint8_t* mask,
                         const SampleScan& scan, bool rebase, const std::array<double, 3>& origin,
                         const Outputs& out, ShadeStats& stats);

}  // namespace clshade
