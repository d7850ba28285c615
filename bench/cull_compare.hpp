// Culled outputs against the unculled outputs of the same mode. ShadeOptions::cull_threshold
// promises that every output channel stays within T of the unculled result plus the precision
// mode's own bound (docs/NUMERICS.md); this measures how close a run came to that allowance.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade::bench {

struct CullDiff {
  std::array<double, 3> max_abs{0.0, 0.0, 0.0};  // max |culled - unculled| per colour channel
  double max_abs_all = 0.0;                      // the largest of the three
  // max over every value of |culled - unculled| / (T + the mode's bound at |unculled|): at most
  // 1 when the promise holds. Null for modes without a per-value bound (reference).
  std::optional<double> allowance_ratio;
  std::size_t over_allowance = 0;  // values beyond the allowance
  std::size_t nonfinite = 0;       // values where either output is NaN or infinite
  double mean_unculled = 0.0;      // mean unculled value over the shaded samples: the level T is
                                   // read against
};

// The largest shininess or spot exponent of the scene: the p of docs/NUMERICS.md's bounds.
double largest_exponent(const Scene& scene);

// The bound of docs/NUMERICS.md for an output of magnitude `ref`: precise 64 * 2^-23 * (1 + p)
// * |ref| + 2^-24; fast 1/1024 up to |ref| = 1 and 1e-3 |ref| above, with 16 * 2^-24 * p |ref|
// beyond p = 1e4; half storage adds 2^-11 |ref| + 2^-25. Null for the reference mode, whose
// bound is relative to each term's magnitude, which the outputs do not show.
std::optional<double> precision_bound(Precision precision, bool half_storage, double p, double ref);

// `values` rgb values (3 per sample); `mask` (one per sample, may be null) excludes background
// from the mean.
CullDiff compare_culled(const float* culled, const float* unculled, std::size_t values,
                        double threshold, Precision precision, bool half_storage, double p,
                        const std::uint8_t* mask = nullptr);
CullDiff compare_culled(const double* culled, const double* unculled, std::size_t values,
                        double threshold, Precision precision, bool half_storage, double p,
                        const std::uint8_t* mask = nullptr);

}  // namespace clshade::bench
