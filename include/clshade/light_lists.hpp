// Culling's light lists on their own (docs/CULLING.md): the tiles that Shader::shade groups the
// samples into when ShadeOptions::cull_threshold >= 0, and the lights each tile evaluates. For
// tools that inspect or time culling, or that tile their own work the same way; shading never
// needs them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "clshade/samples.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade {

struct LightLists {
  unsigned tile_size = 0;  // samples per tile (the last tile may hold fewer)
  std::size_t tiles = 0;
  // The shaded samples (not masked out), by index, in tile order: tile t is
  // order[t * tile_size .. min((t + 1) * tile_size, order.size())).
  std::vector<std::uint32_t> order;
  // Per tile, the bounding box of its positions: min x, y, z, then max x, y, z.
  std::vector<float> boxes;
  // Per tile, how many lights it evaluates.
  std::vector<std::uint32_t> counts;
  double mean_lights = 0.0;        // lights evaluated per shaded sample, on average
  double max_dropped_bound = 0.0;  // as ShadeStats::cull_bound
  double order_seconds = 0.0;      // putting the samples in tile order
  double list_seconds = 0.0;       // building the lists from the ordered samples
};

// The tiles and lists a culled shade() of `samples` with `options` builds: the same tile order
// (cull_tile_size, image_width) and the same lists (cull_threshold, cull_normal_cone), with the
// positions as given (no origin is applied) and, with half_storage, rounded through half as the
// shaded ones are. Throws InputError for what shade() would reject in
// its samples and options, and when options.cull_threshold is negative (culling off).
LightLists build_light_lists(const Scene& scene, const Samples& samples,
                             const ShadeOptions& options);

}  // namespace clshade
