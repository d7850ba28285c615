#include "half_convert.hpp"

#include <CL/cl_half.h>

#include <algorithm>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#include <immintrin.h>
#define CLSHADE_F16C_DISPATCH 1
#endif

namespace clshade {

cl_half float_to_half_scalar(float v) {
  // std::max/std::min keep a NaN (their comparisons are false for it).
  v = std::min(std::max(v, -65504.0f), 65504.0f);
  return cl_half_from_float(v, CL_HALF_RTE);
}

float half_to_float_scalar(cl_half h) { return cl_half_to_float(h); }

namespace {

#ifdef CLSHADE_F16C_DISPATCH
// vmaxps/vminps return their second operand when either is NaN, so the NaN goes second: the
// same as the scalar clamp. Rounding: immediate 0, to nearest even, whatever MXCSR says.
__attribute__((target("avx,f16c"))) void floats_to_halves_f16c(const float* src, cl_half* dst,
                                                               std::size_t n) {
  const __m256 lo = _mm256_set1_ps(-65504.0f), hi = _mm256_set1_ps(65504.0f);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(src + i);
    const __m256 c = _mm256_min_ps(hi, _mm256_max_ps(lo, v));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), _mm256_cvtps_ph(c, 0));
  }
  for (; i < n; ++i) dst[i] = float_to_half_scalar(src[i]);
}

__attribute__((target("avx,f16c"))) void halves_to_floats_f16c(const cl_half* src, float* dst,
                                                               std::size_t n) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i));
    _mm256_storeu_ps(dst + i, _mm256_cvtph_ps(h));
  }
  for (; i < n; ++i) dst[i] = half_to_float_scalar(src[i]);
}

// CPUID leaf 1 and XGETBV, since Clang 14's __builtin_cpu_supports does not know "f16c": the
// CPU has AVX and F16C, and the OS saves the ymm registers (XCR0 bits 1 and 2).
bool have_f16c() {
  static const bool yes = [] {
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
    const unsigned osxsave = 1u << 27, avx = 1u << 28, f16c = 1u << 29;
    if ((c & (osxsave | avx | f16c)) != (osxsave | avx | f16c)) return false;
    unsigned lo = 0, hi = 0;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return (lo & 6u) == 6u;
  }();
  return yes;
}
#endif

}  // namespace

void floats_to_halves(const float* src, cl_half* dst, std::size_t n) {
#ifdef CLSHADE_F16C_DISPATCH
  if (have_f16c()) return floats_to_halves_f16c(src, dst, n);
#endif
  for (std::size_t i = 0; i < n; ++i) dst[i] = float_to_half_scalar(src[i]);
}

void halves_to_floats(const cl_half* src, float* dst, std::size_t n) {
#ifdef CLSHADE_F16C_DISPATCH
  if (have_f16c()) return halves_to_floats_f16c(src, dst, n);
#endif
  for (std::size_t i = 0; i < n; ++i) dst[i] = half_to_float_scalar(src[i]);
}

}  // namespace clshade
