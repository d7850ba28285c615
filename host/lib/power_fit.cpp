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

// q(x) as kernels/model.cl (pow_split) evaluates it: Horner's rule from the highest term.
float q_float(float x, const PowerFit& c) {
  const float t = x - 1.0f;
  float h = c[c.size() - 1];
  for (std::size_t k = c.size() - 1; k-- > 0;) h = std::fma(t, h, c[k]);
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

PowerFitError power_fit_error(float shininess, const PowerFit& c) {
  PowerFitError e;
  const double p = shininess;
  const unsigned n = static_cast<unsigned>(std::floor(p));
  // q's slope on [0, 1] is at most lip, so between grid points q moves by at most lip / kGrid
  // (and h, whose slope is smaller, by less): the checks of q and h keep that much margin.
  double lip = 0;
  for (std::size_t k = 0; k < c.size(); ++k) lip += static_cast<double>(k + 1) * std::abs(c[k]);
  const double margin = lip / kGrid;
  for (int i = 0; i <= kGrid; ++i) {
    const float x = static_cast<float>(static_cast<double>(i) / kGrid);
    const double q = q_float(x, c);
    // q = 1 + t h(t) <= 1 exactly where h(t) = c1 + t (c2 + ...) >= 0, for t in [-1, 0].
    const double t = static_cast<double>(x) - 1.0;
    double h = 0;
    for (std::size_t k = c.size(); k-- > 0;) h = c[k] + t * h;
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

// q of degree `degree` for x^f, f = p - floor(p): x^f = 1 + t g(t), t = x - 1, with
// g(t) = ((1 + t)^f - 1) / t smooth on [t_lo, 0], t_lo = 2^(-20/p) - 1; g is interpolated at
// the `degree` Chebyshev nodes of that interval (none of them 0), which is within a small
// factor of the best polynomial of its degree.
PowerFit interpolate(double p, unsigned degree) {
  const double f = p - std::floor(p);
  const double t_lo = std::pow(2.0, -20.0 / p) - 1.0;
  double node[CLSHADE_POW_FIT_TERMS], d[CLSHADE_POW_FIT_TERMS];
  for (unsigned k = 0; k < degree; ++k) {
    node[k] = 0.5 * t_lo * (1.0 - std::cos((2 * k + 1) * M_PI / (2.0 * degree)));
    d[k] = std::expm1(f * std::log1p(node[k])) / node[k];
  }
  // Newton's divided differences in place: d[k] becomes g[node_0, ..., node_k].
  for (unsigned j = 1; j < degree; ++j)
    for (unsigned k = degree - 1; k >= j; --k) d[k] = (d[k] - d[k - 1]) / (node[k] - node[k - j]);
  // The Newton form d0 + (t - node_0) (d1 + (t - node_1) (d2 + ...)) in monomials, innermost
  // first: m(t) <- m(t) (t - node_k) + d_k.
  double m[CLSHADE_POW_FIT_TERMS] = {};
  m[0] = d[degree - 1];
  for (unsigned k = degree - 1; k-- > 0;) {
    for (unsigned j = degree - 1; j > 0; --j) m[j] = m[j - 1] - node[k] * m[j];
    m[0] = d[k] - node[k] * m[0];
  }
  PowerFit c{};
  for (unsigned k = 0; k < degree; ++k) c[k] = static_cast<float>(m[k]);
  return c;
}

// The fit of `shininess` of the lowest degree from 3 on whose error is at most `budget` +
// `per_squaring` (n + 16) where the power matters; all 0 if none is.
PowerFit fit(float shininess, double budget, double per_squaring) {
  const PowerFit none{};
  const double p = shininess;
  if (!(p > 0) || p >= 2.0 * CLSHADE_POW_MAX_INTEGER || p == std::floor(p)) return none;
  const double allowed = budget + per_squaring * (std::floor(p) + 16);
  for (unsigned degree = 3; degree <= CLSHADE_POW_FIT_TERMS; ++degree) {
    const PowerFit c = interpolate(p, degree);
    if (!(c[0] > 0.0f) || c[degree - 1] == 0.0f) continue;
    const PowerFitError e = power_fit_error(shininess, c);
    if (e.max_relative <= allowed && e.max_absolute <= kMatters && e.q_in_unit_interval) return c;
  }
  return none;
}

// Every call packs its materials and names its program with the fits: each distinct shininess
// is fitted (and checked, about 0.2 ms a degree tried) once per process and mode. Leaked on
// purpose, so that no call made during static destruction finds it gone.
PowerFit remembered_fit(float shininess, bool precise) {
  static std::mutex mutex;
  static auto* memo = new std::unordered_map<std::uint64_t, PowerFit>();
  std::uint32_t bits;
  std::memcpy(&bits, &shininess, sizeof bits);
  const std::uint64_t key = (static_cast<std::uint64_t>(precise) << 32) | bits;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = memo->find(key);
    if (it != memo->end()) return it->second;
  }
  const PowerFit c = precise ? fit(shininess, kPrecisePowerFitMaxRelativeError, 0x1p-24)
                             : fit(shininess, kPowerFitMaxRelativeError, 0.0);
  std::lock_guard<std::mutex> lock(mutex);
  if (memo->size() >= 4096) memo->clear();  // a bound for programs that try many exponents
  memo->emplace(key, c);
  return c;
}

}  // namespace

PowerFit fast_power_fit(float shininess) { return remembered_fit(shininess, false); }

PowerFit precise_power_fit(float shininess) { return remembered_fit(shininess, true); }

PowerFit power_fit(Precision precision, float shininess) {
  if (precision == Precision::Reference) return PowerFit{};
  return remembered_fit(shininess, precision == Precision::Precise);
}

unsigned power_fit_degree(const PowerFit& c) {
  for (std::size_t k = c.size(); k > 0; --k)
    if (c[k - 1] != 0.0f) return static_cast<unsigned>(k);
  return 0;
}

}  // namespace clshade
