// build_light_lists (clshade/light_lists.hpp): the culled path's tile order and light lists
// (cull.hpp), without the shading around them.
#include "clshade/light_lists.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "clshade/errors.hpp"
#include "cull_path.hpp"
#include "light_model.hpp"
#include "validate.hpp"

namespace clshade {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

LightLists build_light_lists(const Scene& scene, const Samples& given,
                             const ShadeOptions& options) {
  const std::size_t n = given.size();
  check_options(options, Outputs{}, n);
  if (options.cull_threshold < 0)
    throw InputError("build_light_lists needs ShadeOptions::cull_threshold >= 0 (culling on)");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw InputError("light culling takes at most 2^32 - 1 samples per call");
  const SampleScan scan = validate_samples(scene, given, nullptr, options, true);
  Samples samples = given;
  if (!scan.mask.empty()) {  // ShadeAsZero: the non-finite samples are left out too
    samples.mask = scan.mask.data();
    samples.mask_count = n;
  }
  LightLists out;
  out.tile_size = cull_tile_size(options);
  if (!scan.any) return out;

  auto t0 = std::chrono::steady_clock::now();
  const double lo[3] = {scan.lo[0], scan.lo[1], scan.lo[2]};
  const double hi[3] = {scan.hi[0], scan.hi[1], scan.hi[2]};
  out.order = tile_order(samples, options.image_width, out.tile_size, lo, hi);
  out.order_seconds = seconds_since(t0);

  // The copy the culled path makes, positions as given: rounded through half with half storage,
  // as shade() rounds them before its lists.
  const TiledCopy copy = gather(samples, out.order, false, {0.0, 0.0, 0.0}, options.half_storage);
  t0 = std::chrono::steady_clock::now();
  const TileLists lists = build_tile_lists(scene, derive_lights(scene), copy.tiled(), out.tile_size,
                                           options.cull_threshold, options.cull_normal_cone);
  out.list_seconds = seconds_since(t0);

  out.tiles = lists.tiles;
  out.counts = lists.counts;
  out.mean_lights = lists.mean_lights;
  out.max_dropped_bound = lists.max_dropped_bound;
  out.boxes.resize(6 * out.tiles);
  const std::size_t m = out.order.size();
  for (std::size_t t = 0; t < out.tiles; ++t) {
    const std::size_t a = t * out.tile_size, b = std::min(m, a + out.tile_size);
    for (int k = 0; k < 3; ++k) {
      const std::vector<float>& plane = copy.planes[k];
      const auto [l, h] = std::minmax_element(plane.begin() + a, plane.begin() + b);
      out.boxes[6 * t + k] = *l;
      out.boxes[6 * t + 3 + k] = *h;
    }
  }
  return out;
}

}  // namespace clshade
