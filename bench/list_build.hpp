// Light lists for culling at T = 0, built on the host (the library's builder) against a flat
// device kernel (bench/tile_lists.cl), on the same tiles: the measurement behind building them
// on the host (docs/CULLING.md).
#pragma once

#include <nlohmann/json.hpp>

#include "clshade/context.hpp"
#include "clshade/samples.hpp"
#include "clshade/scene.hpp"

namespace clshade::bench {

// Times both builders `repetitions` times on `samples` (an image of `image_width` columns) and
// the ranged lights of `scene`, with the library's default tiles. Returns the medians (ms), the
// tile count and the list entries each found (they must agree).
nlohmann::ordered_json measure_list_build(Context& context, const Scene& scene,
                                          const Samples& samples, std::size_t image_width,
                                          int repetitions);

}  // namespace clshade::bench
