/* Arithmetic of Precision::Fast: the range reductions of math_precise.cl with cheaper
 * approximations and no divisions. Each function's error over its whole input range is measured
 * by tests/math_test.cpp (docs/NUMERICS.md). */

#ifdef CLSHADE_HAVE_ESTIMATES
/* The reciprocal square root keeps its Newton step: it normalises the light direction, whose
 * error a power p multiplies by p. So does the reciprocal (the attenuation), although its bare
 * estimate (below 1.5 * 2^-12) would be within the fast bound: measured with clshade-bench on
 * PoCL 3.1, AVX2 (AMD EPYC, Zen 3), the bench scene at p = 32 ran 0 to 16% slower than precise
 * with the bare estimate (fast 0.81 to 0.95 G sample-lights/s against precise 0.81 to 1.07, four
 * runs) and 0 to 9% faster with the step (0.75, 1.03 and 0.94 against 0.69, 0.97 and 0.94,
 * three runs): the two FMAs cost less than what the compiler made of the shorter chain. */
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) {
  const realv y = rsqrt_estimate(x);
  return y * fma(-0.5f * x * y, y, 1.5f);
}
CLSHADE_INLINE realv clshade_recip_nr(const realv x) {
  const realv y = recip_estimate(x);
  return fma(y, fma(-x, y, 1.0f), y);
}
#else
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) { return rsqrt(x); }
CLSHADE_INLINE realv clshade_recip_nr(const realv x) { return 1.0f / x; }
#endif

/* log2(x) for positive normal x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), and
 * log2(m) = (m - 1) q(m) with q a degree-4 least-squares fit of log2(m)/(m - 1). The factor
 * (m - 1) keeps the error relative (below 5.8e-5), so a power x^p keeps its relative error
 * below about 10 * 0.69 * 5.8e-5 wherever x^p > 2^-10, whatever p. No division. */
CLSHADE_INLINE realv clshade_log2(const realv x) {
  intv e;
  const realv m = clshade_split_sqrt2(x, &e);
  const realv t = m - 1.0f;
  const realv t2 = t * t;
  const realv a0 = fma(t, -0.72064451f, 1.44263934f);
  const realv a1 = fma(t, -0.38942562f, 0.48582341f);
  const realv q = fma(t2, fma(t2, 0.24939061f, a1), a0);
  return fma(t, q, CONVERT_REALV(e));
}

/* 2^y for y <= 0, as in math_precise.cl with the Taylor series cut at f^4 (relative error
 * below 6e-5); both polynomials by Estrin's scheme, as there. */
CLSHADE_INLINE realv clshade_exp2(const realv y) {
  const realv yc = fmax(y, -126.0f);
  const realv k = clshade_round_small(yc);
  const realv f = yc - k;
  const realv f2 = f * f;
  const realv a0 = fma(f, 6.9314718e-01f, 1.0f);
  const realv a1 = fma(f, 5.5504109e-02f, 2.4022651e-01f);
  const realv p = fma(f2, fma(f2, 9.6181291e-03f, a1), a0);
  const realv scale = AS_REALV((CONVERT_INTV(k) + 127) << 23);
  return (y < -126.0f) ? ZERO : p * scale;
}

CLSHADE_INLINE realv clshade_rsqrt(const realv x) { return rsqrt(x); }

/* x^p for x in [0, 1] and p >= 0, with 0^0 = 1 and 0^p = 0; the tests nested as in
 * math_precise.cl. */
CLSHADE_INLINE realv clshade_pow01(const realv x, const realv p) {
  const realv r = clshade_exp2(p * clshade_log2(x));
  return (x == (REAL)0) ? ((p == (REAL)0) ? ONE : ZERO) : r;
}
