// The power of a non-integer shininess p = n + f (n = floor(p)) in Precision::Fast, and in
// Precision::Precise where the fit is accurate enough: x^p is taken as x^n, by repeated
// squaring, times a polynomial q(x) = 1 + t (c1 + t (c2 + ...)), t = x - 1, of degree 3 to 5
// that the host fits to x^f (kernels/model.cl, pow_split). The fit only needs to hold where x^p
// matters, x^p >= 2^-20, and that interval shrinks towards x = 1 as p grows: the lowest degree
// that meets the mode's error budget is taken, a cubic from p of about 22 on in fast and 45 in
// precise, degree 5 from about 11 and 20. It replaces exp2(p log2 x) (two range reductions and
// two polynomials) by a few multiplications.
#pragma once

#include <array>

#include "clshade/shader.hpp"
#include "layout.h"

namespace clshade {

// The relative error a fit may have over [2^(-20/p), 1], measured on the host in float
// arithmetic as the kernel evaluates it; a fit above it is not used.
constexpr double kPowerFitMaxRelativeError = 1.0 / 4096;

// c1 .. c5 of q, those above its degree 0; all 0 where this power is better taken another way.
using PowerFit = std::array<float, CLSHADE_POW_FIT_TERMS>;

// The fit of fast, or all 0 where the power is better taken another way: an integer p (exact
// repeated squaring), p of 512 or more (n needs more bits than the squaring loop takes), or a
// p too small for a polynomial of degree 5 to reach kPowerFitMaxRelativeError. c1 > 0 whenever
// a fit is used. Remembered per shininess; safe to call from any thread.
PowerFit fast_power_fit(float shininess);

// Precision::Precise takes such a fit where it is accurate enough for precise: where x^n q(x)
// is within kPrecisePowerFitMaxRelativeError of x^p beyond what the squarings of x^n cost
// anyway ((n + 16) roundings of 2^-24, which precise's integer exponents pay too). 2^-17 is
// under the 8e-6 that precise's own exp2(p log2 x) is tested to (tests/math_test.cpp), so
// precise loses nothing where it takes the fit; the interval shrinks as p grows, and a
// polynomial of degree 5 gets there from p of about 20 on.
constexpr double kPrecisePowerFitMaxRelativeError = 0x1p-17;
PowerFit precise_power_fit(float shininess);

// The fit that `precision` takes: fast's, precise's, or none in reference mode (double).
PowerFit power_fit(Precision precision, float shininess);

// The degree of q: the index of its highest coefficient that is not 0, or 0 for no fit.
unsigned power_fit_degree(const PowerFit& c);

}  // namespace clshade
