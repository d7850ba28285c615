#include "cull_compare.hpp"

#include <algorithm>
#include <cmath>

namespace clshade::bench {
namespace {

template <typename T>
CullDiff compare_impl(const T* culled, const T* unculled, std::size_t values, double threshold,
                      Precision precision, bool half_storage, double p, const std::uint8_t* mask) {
  CullDiff d;
  const bool bounded = precision_bound(precision, half_storage, p, 0.0).has_value();
  double worst = 0.0, sum = 0.0;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < values; ++i) {
    const double c = culled[i], u = unculled[i];
    if (!std::isfinite(c) || !std::isfinite(u)) {
      ++d.nonfinite;
      continue;
    }
    if (!mask || mask[i / 3]) {
      sum += u;
      ++counted;
    }
    const double diff = std::fabs(c - u);
    double& channel = d.max_abs[i % 3];
    channel = std::max(channel, diff);
    if (!bounded) continue;
    const double allowance = threshold + *precision_bound(precision, half_storage, p, std::fabs(u));
    worst = std::max(worst, diff / allowance);
    if (diff > allowance) ++d.over_allowance;
  }
  d.max_abs_all = std::max({d.max_abs[0], d.max_abs[1], d.max_abs[2]});
  if (bounded) d.allowance_ratio = worst;
  d.mean_unculled = counted ? sum / counted : 0.0;
  return d;
}

}  // namespace

double largest_exponent(const Scene& scene) {
  double p = 0.0;
  for (const Material& m : scene.materials()) p = std::max(p, static_cast<double>(m.shininess));
  for (const Light& l : scene.lights())
    if (l.type == LightType::Spot) p = std::max(p, static_cast<double>(l.exponent));
  return p;
}

std::optional<double> precision_bound(Precision precision, bool half_storage, double p,
                                      double ref) {
  ref = std::fabs(ref);
  double b = 0.0;
  switch (precision) {
    case Precision::Reference:
      return std::nullopt;
    case Precision::Precise:
      b = 64.0 * 0x1p-23 * (1.0 + p) * ref + 0x1p-24;
      break;
    case Precision::Fast:
      b = ref <= 1.0 ? 1.0 / 1024.0 : 1e-3 * ref;
      if (p > 1e4) b += 16.0 * 0x1p-24 * p * ref;
      break;
  }
  if (half_storage) b += 0x1p-11 * ref + 0x1p-25;
  return b;
}

CullDiff compare_culled(const float* culled, const float* unculled, std::size_t values,
                        double threshold, Precision precision, bool half_storage, double p,
                        const std::uint8_t* mask) {
  return compare_impl(culled, unculled, values, threshold, precision, half_storage, p, mask);
}

CullDiff compare_culled(const double* culled, const double* unculled, std::size_t values,
                        double threshold, Precision precision, bool half_storage, double p,
                        const std::uint8_t* mask) {
  return compare_impl(culled, unculled, values, threshold, precision, half_storage, p, mask);
}

}  // namespace clshade::bench
