#include "power_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <unordered_map>

#include "layout.h"

namespace clshade {

namespace {

constexpr double kMatters = 0x1p-20;  // below this a power is under every output bound's floor
constexpr int kGrid = 1024;  // q - x^f has a handful of extrema: far finer than they are apart

// x^n by the kernel's repeated squaring (model.cl, powi_uniform), in float.
float powi_float(float x, unsigned n) {
  float r = 1.0f, b = x;
  for (unsigned bit = 0; bit < 9 && (n >> bit) != 0; ++bit) {
    if ((n >> bit) & 1u) r *= b;
    b *= b;
  }
  return r;
}

// q(x) as kernels/model.cl (pow_split) evaluates it.
float q_float(float x, const std::array<float, 3>& c) {
  const float t = x - 1.0f;
  const float h = std::fma(t, std::fma(t, c[2], c[1]), c[0]);
  return std::fma(t, h, 1.0f);
}

// The largest relative error of x^n q(x) against x^p in double where x^p >= 2^-20, over a fine
// grid and evaluated in float as the kernel does; also the largest absolute error below 2^-20
// and whether q stays in [0, 1] on [0, 1].
struct PowerFitError {
  double max_relative = 0;  // where x^p >= 2^-20
  double max_absolute = 0;  // where x^p < 2^-20
  bool q_in_unit_interval = true;
};

PowerFitError power_fit_error(float shininess, const std::array<float, 3>& c) {
  PowerFitError e;
  const double p = shininess;
  const unsigned n = static_cast<unsigned>(std::floor(p));
  // q's slope on [0, 1] is at most lip, so between grid points q moves by at most lip / kGrid:
  // the checks of q against 0 and 1 keep that much margin.
  const double lip = std::abs(c[0]) + 2 * std::abs(c[1]) + 3 * std::abs(c[2]);
  const double margin = lip / kGrid;
  for (int i = 0; i <= kGrid; ++i) {
    const float x = static_cast<float>(static_cast<double>(i) / kGrid);
    const double q = q_float(x, c);
    // q <= 1 exactly where t h <= 0, i.e. where c1 + t (c2 + t c3) >= 0 for t in [-1, 0].
    const double t = static_cast<double>(x) - 1.0;
    const double h = c[0] + t * (c[1] + t * c[2]);
    if (!(h >= margin || (i == kGrid && h >= 0)) || !(q >= margin)) e.q_in_unit_interval = false;
  }
  // The relative error where the power matters, on a grid in [x_lo, 1] and one below it.
  const double x_lo = std::pow(2.0, -20.0 / p);
  for (int i = 0; i <= kGrid; ++i) {
    for (const double x_d : {x_lo + (1.0 - x_lo) * i / kGrid, x_lo * i / kGrid}) {
      const float x = static_cast<float>(x_d);
      const double want = std::pow(static_cast<double>(x), p);
      const double got = static_cast<double>(powi_float(x, n)) * q_float(x, c);
      if (want >= kMatters)
        e.max_relative = std::max(e.max_relative, std::abs(got - want) / want);
      else
        e.max_absolute = std::max(e.max_absolute, std::abs(got - want));
    }
  }
  return e;
}

// The fit of `shininess` if its error is at most `budget` + `per_squaring` (n + 16) where the
// power matters; {0, 0, 0} otherwise.
std::array<float, 3> fit(float shininess, double budget, double per_squaring) {
  const std::array<float, 3> none{0.0f, 0.0f, 0.0f};
  const double p = shininess;
  if (!(p > 0) || p >= 2.0 * CLSHADE_POW_MAX_INTEGER || p == std::floor(p)) return none;
  const double f = p - std::floor(p);
  // x^f = 1 + t g(t), t = x - 1, with g(t) = ((1 + t)^f - 1) / t smooth on [t_lo, 0]; g is
  // interpolated at the three Chebyshev nodes of that interval (none of them 0), which is
  // within a small factor of the best quadratic.
  const double t_lo = std::pow(2.0, -20.0 / p) - 1.0;
  double node[3], g[3];
  for (int k = 0; k < 3; ++k) {
    node[k] = 0.5 * t_lo * (1.0 - std::cos((2 * k + 1) * M_PI / 6.0));
    g[k] = std::expm1(f * std::log1p(node[k])) / node[k];
  }
  // Newton's divided differences, then the monomial coefficients of g in t.
  const double d01 = (g[1] - g[0]) / (node[1] - node[0]);
  const double d12 = (g[2] - g[1]) / (node[2] - node[1]);
  const double d012 = (d12 - d01) / (node[2] - node[0]);
  const double c3 = d012;
  const double c2 = d01 - d012 * (node[0] + node[1]);
  const double c1 = g[0] - d01 * node[0] + d012 * node[0] * node[1];
  const std::array<float, 3> c{static_cast<float>(c1), static_cast<float>(c2),
                               static_cast<float>(c3)};
  if (!(c[0] > 0.0f)) return none;
  const PowerFitError e = power_fit_error(shininess, c);
  const double allowed = budget + per_squaring * (std::floor(p) + 16);
  if (!(e.max_relative <= allowed) || !(e.max_absolute <= kMatters) || !e.q_in_unit_interval)
    return none;
  return c;
}

// Every call packs its materials and names its program with the fits: each distinct shininess
// is fitted (and checked, about 0.2 ms) once per process and mode. Leaked on purpose, so that
// no call made during static destruction finds it gone.
std::array<float, 3> remembered_fit(float shininess, bool precise) {
  static std::mutex mutex;
  static auto* memo = new std::unordered_map<std::uint64_t, std::array<float, 3>>();
  std::uint32_t bits;
  std::memcpy(&bits, &shininess, sizeof bits);
  const std::uint64_t key = (static_cast<std::uint64_t>(precise) << 32) | bits;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = memo->find(key);
    if (it != memo->end()) return it->second;
  }
  const std::array<float, 3> c = precise ? fit(shininess, kPrecisePowerFitMaxRelativeError, 0x1p-24)
                                         : fit(shininess, kPowerFitMaxRelativeError, 0.0);
  std::lock_guard<std::mutex> lock(mutex);
  if (memo->size() >= 4096) memo->clear();  // a bound for programs that try many exponents
  memo->emplace(key, c);
  return c;
}

}  // namespace

std::array<float, 3> fast_power_fit(float shininess) { return remembered_fit(shininess, false); }

std::array<float, 3> precise_power_fit(float shininess) { return remembered_fit(shininess, true); }

std::array<float, 3> power_fit(Precision precision, float shininess) {
  if (precision == Precision::Reference) return {0.0f, 0.0f, 0.0f};
  return remembered_fit(shininess, precision == Precision::Precise);
}

}  // namespace clshade
