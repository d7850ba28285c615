// The power of a non-integer shininess p = n + f (n = floor(p)) in Precision::Fast, and in
// Precision::Precise from p of about 45 on: x^p is taken as
// x^n, by repeated squaring, times a cubic q(x) = 1 + t (c1 + t (c2 + t c3)), t = x - 1, that
// the host fits to x^f (kernels/model.cl, pow_split). The fit only needs to hold
// where x^p matters, x^p >= 2^-20, and that interval shrinks towards x = 1 as p grows: from
// p of about 22 on a cubic meets fast's error budget, and it replaces exp2(p log2 x) (two
// range reductions and two polynomials) by a few multiplications.
#pragma once

#include <array>

#include "clshade/shader.hpp"

namespace clshade {

// The relative error a fit may have over [2^(-20/p), 1], measured on the host in float
// arithmetic as the kernel evaluates it; a fit above it is not used.
constexpr double kPowerFitMaxRelativeError = 1.0 / 4096;

// {c1, c2, c3}, or {0, 0, 0} where this power is better taken another way: an integer p (exact
// repeated squaring), p of 512 or more (n needs more bits than the squaring loop takes), or a
// p too small for a cubic to reach kPowerFitMaxRelativeError. c1 > 0 whenever a fit is used.
// Remembered per shininess; safe to call from any thread.
std::array<float, 3> fast_power_fit(float shininess);

// Precision::Precise takes the same fit where it is accurate enough for precise: where x^n q(x)
// is within kPrecisePowerFitMaxRelativeError of x^p beyond what the squarings of x^n cost
// anyway ((n + 16) roundings of 2^-24, which precise's integer exponents pay too). 2^-17 is
// under the 8e-6 that precise's own exp2(p log2 x) is tested to (tests/math_test.cpp), so
// precise loses nothing where it takes the fit; the interval shrinks as p grows, and a cubic
// gets there from p of about 45 on.
constexpr double kPrecisePowerFitMaxRelativeError = 0x1p-17;
std::array<float, 3> precise_power_fit(float shininess);

// The fit that `precision` takes: fast's, precise's, or none in reference mode (double).
std::array<float, 3> power_fit(Precision precision, float shininess);

}  // namespace clshade
