// Float <-> half conversions of whole arrays, for half storage's host staging (stage.cpp): the
// F16C instructions eight values at a time where the CPU has them, else cl_half.h value by
// value. Both give the same bits (tests/half_convert_test.cpp).
#pragma once

#include <CL/cl_platform.h>

#include <cstddef>

namespace clshade {

// dst[i] = src[i] rounded to the nearest half, ties to even, after saturating to +-65504: a
// finite float never becomes an infinite half (docs/NUMERICS.md). NaN stays NaN.
void floats_to_halves(const float* src, cl_half* dst, std::size_t n);

// dst[i] = src[i] exactly (every half is a float).
void halves_to_floats(const cl_half* src, float* dst, std::size_t n);

// The value-by-value conversions, which the array functions must match bit for bit.
cl_half float_to_half_scalar(float v);
float half_to_float_scalar(cl_half h);

}  // namespace clshade
