#include "cull_path.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "clshade/errors.hpp"
#include "half_convert.hpp"
#include "parallel.hpp"
#include "validate.hpp"

namespace clshade {

bool culling_applies(const ShadeOptions& options, const LightModel& lights) {
  if (!(options.cull_threshold >= 0)) return false;
  return lights.any_positional && (options.cull_threshold > 0 || lights.any_range);
}

namespace {

// What half storage makes of v: staging's own conversion (half_convert.hpp), and back.
float through_half(float v) { return half_to_float_scalar(float_to_half_scalar(v)); }

// Outputs in tile order: staging arrays for those the caller asked for.
struct TiledOutputs {
  std::vector<float> staged[4];
  std::vector<double> staged_double;
  StageOutputs inner;
  TiledOutputs(const Outputs& out, std::size_t m) {
    const bool wanted[4] = {bool(out.rgb), bool(out.ambient), bool(out.diffuse),
                            bool(out.specular)};
    float** inner_out[4] = {&inner.rgb, &inner.ambient, &inner.diffuse, &inner.specular};
    for (int i = 0; i < 4; ++i) {
      if (!wanted[i]) continue;
      staged[i].resize(3 * std::max<std::size_t>(m, 1));
      *inner_out[i] = staged[i].data();
    }
    if (out.rgb_double) {
      staged_double.resize(3 * std::max<std::size_t>(m, 1));
      inner.rgb_double = staged_double.data();
    }
  }

  // Back in the caller's order; samples that were not tiled (masked out) are 0.
  void scatter(const std::vector<std::uint32_t>& order, std::size_t n, const TileLists& lists,
               unsigned tile_size, const Outputs& out) const {
    const std::size_t m = order.size();
    float* user[4] = {out.rgb.data, out.ambient.data, out.diffuse.data, out.specular.data};
    for (int i = 0; i < 4; ++i) {
      if (!user[i]) continue;
      if (m < n) std::fill(user[i], user[i] + 3 * n, 0.0f);
      float* dst = user[i];
      const float* src = staged[i].data();
      parallel_for(m, [&](std::size_t j0, std::size_t j1) {
        for (std::size_t j = j0; j < j1; ++j)
          for (int k = 0; k < 3; ++k) dst[3 * order[j] + k] = src[3 * j + k];
      });
    }
    if (out.rgb_double) {
      double* dst = out.rgb_double.data;
      std::fill(dst, dst + 3 * n, 0.0);
      for (std::size_t j = 0; j < m; ++j)
        for (int k = 0; k < 3; ++k) dst[3 * order[j] + k] = staged_double[3 * j + k];
    }
    if (out.lights) {
      std::uint32_t* dst = out.lights.data;
      std::fill(dst, dst + n, 0u);
      for (std::size_t j = 0; j < m; ++j) dst[order[j]] = lists.counts[j / tile_size];
    }
  }
};

}  // namespace

TiledCopy gather(const Samples& samples, const std::vector<std::uint32_t>& order, bool rebase,
                 const std::array<double, 3>& origin, bool half_storage) {
  const std::size_t m = order.size();
  TiledCopy t;
  for (auto& p : t.planes) p.resize(m);
  if (samples.has_materials()) t.materials.resize(m);
  const Vec3Input* vecs[2] = {&samples.positions, &samples.normals};
  for (int a = 0; a < 2; ++a) {
    const Vec3Input& v = *vecs[a];
    const bool shift = a == 0 && rebase;
    parallel_for(m, [&](std::size_t j0, std::size_t j1) {
      for (std::size_t j = j0; j < j1; ++j) {
        float xyz[3];
        v.get(order[j], xyz);
        for (int k = 0; k < 3; ++k)
          t.planes[3 * a + k][j] =
              shift ? static_cast<float>(static_cast<double>(xyz[k]) - origin[k]) : xyz[k];
      }
    });
  }
  if (!t.materials.empty())
    parallel_for(m, [&](std::size_t j0, std::size_t j1) {
      for (std::size_t j = j0; j < j1; ++j) t.materials[j] = samples.material(order[j]);
    });
  if (half_storage)
    for (auto& plane : t.planes)
      parallel_for(plane.size(), [&](std::size_t j0, std::size_t j1) {
        for (std::size_t j = j0; j < j1; ++j) plane[j] = through_half(plane[j]);
      });
  return t;
}

PlainResult shade_culled(const CulledCall& call, const Samples& samples_in,
                         const std::uint8_t* mask, const SampleScan& scan, bool rebase,
                         const std::array<double, 3>& origin, const Outputs& out,
                         ShadeStats& stats) {
  const auto tc = std::chrono::steady_clock::now();
  const ShadeOptions& options = call.options;
  Samples samples = samples_in;
  if (mask) {
    samples.mask = mask;
    samples.mask_count = samples.size();
  }
  const std::size_t n = samples.size();
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw InputError("light culling takes at most 2^32 - 1 samples per call");
  const unsigned tile_size = cull_tile_size(options);
  const double lo[3] = {scan.lo[0], scan.lo[1], scan.lo[2]};
  const double hi[3] = {scan.hi[0], scan.hi[1], scan.hi[2]};
  const std::vector<std::uint32_t> order =
      tile_order(samples, options.image_width, tile_size, lo, hi);
  const std::size_t m = order.size();
  const TiledCopy copy =
      gather(samples, order, rebase, origin, call.plain.plan.config.half_storage);
  const TileLists lists = build_tile_lists(call.scene, call.lights, copy.tiled(), tile_size,
                                           options.cull_threshold, options.cull_normal_cone);
  stats.cull_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
  stats.tiles = lists.tiles;
  stats.mean_lights = lists.mean_lights;
  stats.cull_bound = lists.max_dropped_bound;

  TiledOutputs outputs(out, m);
  PlainResult result;
  result.kernel_seconds = 0.0;
  if (m > 0) {
    const Samples tiled_samples = copy.view();
    StageInputs in;
    in.samples = &tiled_samples;
    PlainCall plain = call.plain;
    plain.lists = &lists;
    plain.tile_size = tile_size;
    result = shade_plain(plain, in, outputs.inner);
  }
  outputs.scatter(order, n, lists, tile_size, out);
  return result;
}

}  // namespace clshade
