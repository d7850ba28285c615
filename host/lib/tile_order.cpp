// The tile order of culling (cull.hpp): samples sorted by the Morton code of their quantised
// positions, or by screen region first for an image.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "cull.hpp"
#include "parallel.hpp"

namespace clshade {

namespace {

// The 10 low bits of v spread to every third bit.
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

// Stable LSD radix sort of `index` by `key`, 10 bits per pass over the low `bits` bits. The
// histograms of every pass come from one read of the keys; a pass whose digit is the same for
// every key is skipped.
void radix_sort(std::vector<std::uint64_t>& key, std::vector<std::uint32_t>& index, int bits) {
  const std::size_t n = key.size();
  const int passes = (bits + 9) / 10;
  std::vector<std::array<std::size_t, 1024>> count(passes);
  for (auto& c : count) c.fill(0);
  for (std::uint64_t k : key)
    for (int p = 0; p < passes; ++p) ++count[p][(k >> (10 * p)) & 0x3ffu];
  thread_local std::vector<std::uint64_t> key2;
  thread_local std::vector<std::uint32_t> index2;
  key2.resize(n);
  index2.resize(n);
  for (int p = 0; p < passes; ++p) {
    std::array<std::size_t, 1024>& c = count[p];
    if (std::find(c.begin(), c.end(), n) != c.end()) continue;  // one digit value only
    std::size_t sum = 0;
    for (std::size_t& v : c) {
      const std::size_t here = v;
      v = sum;
      sum += here;
    }
    const int shift = 10 * p;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t d = c[(key[i] >> shift) & 0x3ffu]++;
      key2[d] = key[i];
      index2[d] = index[i];
    }
    key.swap(key2);
    index.swap(index2);
  }
}

// Element i of a Vec3Input, with the planar case inline (this runs once per sample).
inline void load(const Vec3Input& v, std::size_t i, float out[3]) {
  if (v.is_planar()) {
    out[0] = v.x[i];
    out[1] = v.y[i];
    out[2] = v.z[i];
  } else {
    v.get(i, out);
  }
}

}  // namespace

std::vector<std::uint32_t> tile_order(const Samples& samples, std::size_t image_width,
                                      unsigned tile_size, const double lo[3], const double hi[3]) {
  const std::size_t n = samples.size();
  double scale[3];
  for (int k = 0; k < 3; ++k) scale[k] = hi[k] > lo[k] ? 1023.0 / (hi[k] - lo[k]) : 0.0;
  auto morton = [&](std::size_t i) {
    float p[3];
    load(samples.positions, i, p);
    std::uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = std::min(1023.0, std::max(0.0, (p[k] - lo[k]) * scale[k]));
      code |= static_cast<std::uint64_t>(spread_bits(static_cast<std::uint32_t>(q))) << k;
    }
    return code;
  };
  std::vector<std::uint32_t> order;
  std::vector<std::uint64_t> key;
  order.reserve(n);
  if (image_width == 0) {
    key.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (samples.masked_out(i)) continue;
      key.push_back(morton(i));
      order.push_back(static_cast<std::uint32_t>(i));
    }
    radix_sort(key, order, 30);
    return order;
  }
  // Screen tiles: regions of 16 tiles' pixels (64 x 64 for tiles of 256), row by row; within a
  // region, Morton order of the positions, so that a tile does not mix a foreground object with
  // the background behind it. Each region is sorted on its own, in cache.
  std::size_t side = 1;
  while (side * side < 16 * std::size_t{tile_size}) side *= 2;
  const std::size_t height = n / image_width;
  const std::size_t rows = (height + side - 1) / side;
  std::vector<std::vector<std::uint32_t>> row_order(rows);
  parallel_for(rows, [&](std::size_t r0, std::size_t r1) {
    std::vector<std::uint64_t> region_key;
    std::vector<std::uint32_t> region_order;
    for (std::size_t r = r0; r < r1; ++r) {
      const std::size_t ry = r * side;
      for (std::size_t rx = 0; rx < image_width; rx += side) {
        region_key.clear();
        region_order.clear();
        for (std::size_t y = ry; y < std::min(ry + side, height); ++y) {
          for (std::size_t x = rx; x < std::min(rx + side, image_width); ++x) {
            const std::size_t i = y * image_width + x;
            if (samples.masked_out(i)) continue;
            region_key.push_back(morton(i));
            region_order.push_back(static_cast<std::uint32_t>(i));
          }
        }
        radix_sort(region_key, region_order, 30);
        row_order[r].insert(row_order[r].end(), region_order.begin(), region_order.end());
      }
    }
  });
  for (const auto& r : row_order) order.insert(order.end(), r.begin(), r.end());
  return order;
}

}  // namespace clshade
