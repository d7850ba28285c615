// What one shading call must do, independently of how a kernel does it: the nominal flop count
// of the model and the bytes it must move. GFLOP/s, GB/s and the roofline bound are all derived
// from these, so every implementation is measured against the same yardstick.
#pragma once

#include <string>

#include "bench_scene.hpp"
#include "clshade/scene.hpp"

namespace clshade::bench {

// Flop conventions: add, subtract and multiply count 1, a fused multiply-add 2, a division,
// sqrt or rsqrt 1; compares, selects, min, max and clamp 0; pow(x, p) counts kPowFlops (an
// exp2(p log2 x): two short polynomials with their range reductions, and the multiply).
inline constexpr double kPowFlops = 20.0;

// Per sample-light: n.L 5, ambient weight*a_i 6, diffuse 7, L.e 5, Phong R.e 2 (with 2 n.e
// per sample) or Blinn n.h 5, pow 20, specular 7 (= 52 Phong, 55 Blinn for a directional light);
// point and spot lights add w = p - v 3, |w|^2 5, sqrt 1, 1/d 1, L = w/d 3, attenuation 5 (= 18);
// spot lights add the cone: -L.axis 5, pow 20, weight*spot 1 (= 26).
double flops_per_sample_light(LightType type, SpecularModel model);
// Averaged over the light mix.
double flops_per_sample_light(const LightMix& mix, SpecularModel model);
// Per sample, independent of the lights: normalise n 9, e = normalize(eye - v) 12, n.e 5 (and
// 2 n.e 1 for Phong), material combination 21 (= 48 Phong, 47 Blinn).
double flops_per_sample(SpecularModel model);

// How samples are stored where the kernel reads and writes them.
enum class Storage {
  Float,            // float32 inputs and rgb outputs
  Half,             // half inputs and outputs (clshade's half_storage)
  FloatInDoubleOut  // float32 inputs, double rgb outputs (Precision::Reference)
};

// Bytes a kernel must move per sample: six input values (position, normal) read plus three rgb
// values written. The scene's light and material tables are constant and not counted; the
// bench scene has no material indices and no mask.
double bytes_per_sample(Storage storage);

// One line per formula, for --help and the JSON.
std::string flop_formula_text();
std::string byte_formula_text();

}  // namespace clshade::bench
