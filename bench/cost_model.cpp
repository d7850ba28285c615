#include "cost_model.hpp"

namespace clshade::bench {

double flops_per_sample_light(LightType type, SpecularModel model) {
  const double specular_x = model == SpecularModel::Phong ? 2.0 : 5.0;
  const double common = 5 + 6 + 7 + 5 + specular_x + kPowFlops + 7;
  const double distance_and_attenuation = 3 + 5 + 1 + 1 + 3 + 5;
  const double cone = 5 + kPowFlops + 1;
  switch (type) {
    case LightType::Directional:
      return common;
    case LightType::Point:
      return common + distance_and_attenuation;
    case LightType::Spot:
      return common + distance_and_attenuation + cone;
  }
  return common;
}

double flops_per_sample_light(const LightMix& mix, SpecularModel model) {
  const double total = mix.total();
  if (total == 0) return 0.0;
  return (mix.point * flops_per_sample_light(LightType::Point, model) +
          mix.spot * flops_per_sample_light(LightType::Spot, model) +
          mix.directional * flops_per_sample_light(LightType::Directional, model)) /
         total;
}

double flops_per_sample(SpecularModel model) {
  return 9 + 12 + 5 + (model == SpecularModel::Phong ? 1 : 0) + 21;
}

double bytes_per_sample(Storage storage) {
  switch (storage) {
    case Storage::Float:
      return 6 * 4 + 3 * 4;
    case Storage::Half:
      return 6 * 2 + 3 * 2;
    case Storage::FloatInDoubleOut:
      return 6 * 4 + 3 * 8;
  }
  return 0.0;
}

std::string flop_formula_text() {
  return "flops = samples * (flops_per_sample + lights * flops_per_sample_light); "
         "per sample-light: directional 52 (Blinn 55), point 70 (73), spot 96 (99); "
         "per sample 48 (Blinn 47); add/sub/mul/div/sqrt/rsqrt 1, fma 2, pow 20, "
         "compare/select/min/max 0";
}

std::string byte_formula_text() {
  return "bytes = samples * (6 inputs read + 3 rgb outputs written) * element size: "
         "36 B float32, 18 B half storage, 48 B for reference (double outputs)";
}

}  // namespace clshade::bench
