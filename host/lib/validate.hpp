// Stage 1 of a shading call: everything that can be wrong with the caller's samples, outputs
// and options, checked before anything is written. The scans run on every host core.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "clshade/samples.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade {

// What validation learnt about the samples.
struct SampleScan {
  std::size_t nonfinite = 0;  // samples shaded as 0 under NonFinitePolicy::ShadeAsZero
  // Non-empty when some sample was non-finite under ShadeAsZero: the caller's mask with those
  // samples masked out too, to use in its place.
  std::vector<std::uint8_t> mask;
  // The bounding box of the shaded positions, when asked for (OriginMode::Auto, culling);
  // `any` is false when no sample is shaded.
  bool any = false;
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
};

// Throws InputError, naming the input, for a planar input with a null array or an interleaved one
// whose stride is under 3 floats (a hand-built Vec3Input, which the factories would refuse).
void check_vec3_input(const Vec3Input& v, const char* name);

// Output arrays that are missing or too short for `samples` samples.
void check_outputs(const Outputs& out, std::size_t samples);

// ShadeOptions::cull_tile_size, or the 256 that 0 stands for.
unsigned cull_tile_size(const ShadeOptions& options);

// Options that are wrong whatever the samples (culling, output types, enumerators out of range,
// a non-finite origin).
void check_options(const ShadeOptions& options, const Outputs& out, std::size_t samples);

// Throws InputError for mismatched lengths, missing arrays, a material index beyond the scene's
// table, or (under NonFinitePolicy::Reject) non-finite positions or normals, with the count and
// the first index. Masked-out samples are never looked at. `out` null: no outputs to check (a
// call that only reads the samples, such as build_light_lists).
SampleScan validate_samples(const Scene& scene, const Samples& samples, const Outputs* out,
                            const ShadeOptions& options, bool want_box);

}  // namespace clshade
