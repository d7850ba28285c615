// Light culling: spatial tiles of samples and, for each tile, the lights it must evaluate
// (docs/CULLING.md). Everything here runs on the host; the kernels only read the lists.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "clshade/samples.hpp"
#include "clshade/scene.hpp"
#include "light_model.hpp"

namespace clshade {

// The shaded samples (not masked out) in tile order: consecutive runs of `tile_size`
// form the tiles. Every sample not masked out must be finite (Shader::shade has already rejected
// non-finite samples or masked them out). Morton order of the positions quantised over their
// bounding box lo..hi; with image_width > 0, first by screen region of the row-major image (16
// tiles' pixels each, row by row), then in Morton order within a region.
std::vector<std::uint32_t> tile_order(const Samples& samples, std::size_t image_width,
                                      unsigned tile_size, const double lo[3], const double hi[3]);

// Per-tile light lists in the layout the kernel reads: tile t, light group g evaluates
// lights[starts[t * (G + 1) + g] .. starts[t * (G + 1) + g + 1]) with G the number of groups.
struct TileLists {
  std::vector<std::uint32_t> starts;
  std::vector<std::uint32_t> lights;  // indices into the packed light buffer
  std::vector<std::uint32_t> counts;  // lights evaluated by each tile
  std::size_t tiles = 0;
  double max_dropped_bound = 0.0;  // largest summed bound of a tile's dropped lights
  double mean_lights = 0.0;        // per sample
};

// The samples of one tiled batch: planar, in tile order, positions in the frame of `scene`.
struct TiledSamples {
  const float* p[3];
  const float* n[3];
  std::size_t count;
};

// Builds the lists for `scene` (lights in the order and groups of `lights`). threshold 0 drops
// only lights whose range misses a tile; > 0 also drops, per tile, the lights with the smallest
// upper bounds while their sum stays within it.
TileLists build_tile_lists(const Scene& scene, const LightModel& lights,
                           const TiledSamples& samples, unsigned tile_size, double threshold,
                           bool normal_cone);

}  // namespace clshade
