// The benchmark's scene and samples. Everything is seeded, so the same command line always
// shades the same work, and a run with fewer samples shades a prefix of a larger run's samples.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "clshade/samples.hpp"
#include "clshade/scene.hpp"

namespace clshade::bench {

// splitmix64: tiny, and unlike the standard distributions it gives the same numbers with every
// standard library, so results stay comparable between machines.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // [0, 1) with 24 random bits: every value is exactly representable as a float.
  float uniform() { return static_cast<float>(next() >> 40) * 0x1p-24f; }
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  // Uniform on the unit sphere, by rejection from the cube (no transcendental functions, so
  // the same on every libm).
  Vec3 unit_vector() {
    for (;;) {
      const float x = uniform(-1.0f, 1.0f), y = uniform(-1.0f, 1.0f), z = uniform(-1.0f, 1.0f);
      const float r2 = x * x + y * y + z * z;
      if (r2 > 1e-4f && r2 <= 1.0f) {
        const float inv = 1.0f / std::sqrt(r2);
        return Vec3{x * inv, y * inv, z * inv};
      }
    }
  }

 private:
  std::uint64_t state_;
};

struct LightMix {
  unsigned point = 8;
  unsigned spot = 0;
  unsigned directional = 0;

  unsigned total() const { return point + spot + directional; }
  // "point=8,spot=4,directional=1", listing only the non-zero counts.
  std::string describe() const;
};

// Parses "point=8,spot=4,directional=1" (any order, each type at most once, zeros allowed,
// at least one light). Throws std::invalid_argument with a message naming the bad item.
LightMix parse_light_mix(const std::string& text);

// One material (ambient 0.1, diffuse (0.7, 0.2, 0.2), specular 0.5, the given shininess), eye at
// (0, 1, 5), lights placed around the unit cube from per-type seeded streams: point and spot
// lights with attenuation (1, 0.1, 0.01), spot cones of 25 to 50 degrees with exponents 2 to
// 20, directional lights shining downwards.
Scene make_bench_scene(const LightMix& mix, float shininess, SpecularModel model);

// Planar float arrays aligned to 128 bytes: PoCL uses CL_MEM_USE_HOST_PTR memory in place only
// when it is aligned that way, which is how an informed caller would hand samples over.
class AlignedFloats {
 public:
  AlignedFloats() = default;
  explicit AlignedFloats(std::size_t count);
  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  std::size_t size() const { return count_; }
  float& operator[](std::size_t i) { return data_[i]; }
  float operator[](std::size_t i) const { return data_[i]; }

 private:
  struct Free {
    void operator()(float* p) const;
  };
  std::unique_ptr<float[], Free> data_;
  std::size_t count_ = 0;
};

// Positions uniform in the unit cube, unit normals uniform on the sphere.
struct BenchSamples {
  std::size_t count = 0;
  AlignedFloats px, py, pz, nx, ny, nz;

  // Samples [first, first + n).
  Samples view(std::size_t first, std::size_t n) const;
  Samples view() const { return view(0, count); }
  // The six planes in the order px, py, pz, nx, ny, nz.
  const float* plane(int i) const;
};

BenchSamples make_bench_samples(std::size_t count);

}  // namespace clshade::bench
