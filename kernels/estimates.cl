/* Hardware estimates of 1/sqrt(x) and 1/x, where the device has them, for the math files to
 * refine by Newton steps. PoCL lowers rsqrt, native_rsqrt and native_recip to a square root and
 * a division, two of the slowest vector instructions of a CPU, so on x86 the model asks for the
 * estimate instructions themselves (about 12 bits: relative error below 1.5 * 2^-12, 14 bits with
 * AVX-512). CLSHADE_HAVE_ESTIMATES is defined where they exist for this shape's width; elsewhere
 * (GPUs, the scalar shape, the reference precision) the math files use the built-ins, which are
 * fast there. At the end, two steps of the math files' exp2 and log2 done on the bits: the
 * rounding of exp2's argument (a built-in that PoCL expands into far more than it needs) and
 * log2's split of x into a power of two and a mantissa near 1. */

#if !defined(CLSHADE_REAL_IS_DOUBLE) && W >= 4 && defined(__x86_64__)

#if defined(__AVX512F__) && W == 16 && __has_builtin(__builtin_ia32_rsqrt14ps512_mask) && \
    __has_builtin(__builtin_ia32_rcp14ps512_mask)
#define CLSHADE_HAVE_ESTIMATES 1
typedef float clshade_v16sf __attribute__((vector_size(64)));
CLSHADE_INLINE float16 rsqrt_estimate(const float16 x) {
  return __builtin_astype(
      __builtin_ia32_rsqrt14ps512_mask(__builtin_astype(x, clshade_v16sf),
                                       __builtin_astype((float16)(0.0f), clshade_v16sf), (short)-1),
      float16);
}
CLSHADE_INLINE float16 recip_estimate(const float16 x) {
  return __builtin_astype(
      __builtin_ia32_rcp14ps512_mask(__builtin_astype(x, clshade_v16sf),
                                     __builtin_astype((float16)(0.0f), clshade_v16sf), (short)-1),
      float16);
}

#elif defined(__AVX__) && W >= 8 && __has_builtin(__builtin_ia32_rsqrtps256) && \
    __has_builtin(__builtin_ia32_rcpps256)
#define CLSHADE_HAVE_ESTIMATES 1
typedef float clshade_v8sf __attribute__((vector_size(32)));
CLSHADE_INLINE float8 rsqrt_estimate8(const float8 x) {
  return __builtin_astype(__builtin_ia32_rsqrtps256(__builtin_astype(x, clshade_v8sf)), float8);
}
CLSHADE_INLINE float8 recip_estimate8(const float8 x) {
  return __builtin_astype(__builtin_ia32_rcpps256(__builtin_astype(x, clshade_v8sf)), float8);
}
#if W == 8
CLSHADE_INLINE float8 rsqrt_estimate(const float8 x) { return rsqrt_estimate8(x); }
CLSHADE_INLINE float8 recip_estimate(const float8 x) { return recip_estimate8(x); }
#else /* W == 16: two registers */
CLSHADE_INLINE float16 rsqrt_estimate(const float16 x) {
  return (float16)(rsqrt_estimate8(x.lo), rsqrt_estimate8(x.hi));
}
CLSHADE_INLINE float16 recip_estimate(const float16 x) {
  return (float16)(recip_estimate8(x.lo), recip_estimate8(x.hi));
}
#endif

#elif defined(__SSE__) && W == 4 && __has_builtin(__builtin_ia32_rsqrtps) && \
    __has_builtin(__builtin_ia32_rcpps)
#define CLSHADE_HAVE_ESTIMATES 1
typedef float clshade_v4sf __attribute__((vector_size(16)));
CLSHADE_INLINE float4 rsqrt_estimate(const float4 x) {
  return __builtin_astype(__builtin_ia32_rsqrtps(__builtin_astype(x, clshade_v4sf)), float4);
}
CLSHADE_INLINE float4 recip_estimate(const float4 x) {
  return __builtin_astype(__builtin_ia32_rcpps(__builtin_astype(x, clshade_v4sf)), float4);
}
#endif

#endif

/* rint(y) for |y| < 2^22, in two additions: y + 1.5 * 2^23 lies in [2^23, 2^24), where floats
 * are the integers, so the sum rounds y to the nearest integer (ties to even, as rint) and the
 * subtraction is exact. The same k as rint, which PoCL 3.1 expands for float vectors into about
 * fifteen instructions of truncation and fix-up: with this, clshade-bench at p = 31.5 (AVX2,
 * AMD EPYC Zen 3) ran 17% faster in precise and 20% in fast, with the same outputs. No compiler
 * flag of the modes lets (y + c) - c fold to y. */
#ifndef CLSHADE_REAL_IS_DOUBLE
CLSHADE_INLINE realv clshade_round_small(const realv y) { return (y + 12582912.0f) - 12582912.0f; }

/* x = m 2^e with m in [0.70710683, 1.41421354] (the floats nearest sqrt(1/2) and sqrt(2) from
 * inside), for log2: subtracting the bits of the interval's lower end moves a mantissa at or
 * above it into the next octave, so the exponent is the difference's top bits (an arithmetic
 * shift) and the mantissa its low ones. Four integer operations in a chain three deep, where
 * comparing the mantissa with sqrt(2) and halving it took ten; the same m and e as that for
 * every x, 0 (m = 1, e = -127) included. */
CLSHADE_INLINE realv clshade_split_sqrt2(const realv x, intv* e) {
  const intv d = AS_INTV(x) - 0x3f3504f4;
  *e = d >> 23;
  return AS_REALV((d & 0x007fffff) + 0x3f3504f4);
}
#endif
