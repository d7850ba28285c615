/* Transcendentals for Precision::Fast, expanded once per kernel shape like math_precise.cl:
 * the same range reductions with cheaper approximations and no divisions. Each one's error
 * over its whole input range is measured by tests/math_test.cpp (docs/NUMERICS.md). */

/* log2(x) for positive normal x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), and
 * log2(m) = (m - 1) q(m) with q a degree-4 least-squares fit of log2(m)/(m - 1). The factor
 * (m - 1) keeps the error relative (below 5.8e-5), so a power x^p keeps its relative error
 * below about 10 * 0.69 * 5.8e-5 wherever x^p > 2^-10, whatever p. No division. */
static inline realv CLSHADE_FN(log2v)(realv x) {
  const intv bits = CLSHADE_AS_INTV(x);
  intv e = ((bits >> 23) & 0xff) - 127;
  realv m = CLSHADE_AS_REALV((bits & 0x007fffff) | 0x3f800000);
  const intv big = m > 1.41421356f;
  m = big ? m * 0.5f : m;
  e = big ? e + 1 : e;
  const realv t = m - 1.0f;
  realv q = fma(t, 0.24939061f, -0.38942562f);
  q = fma(t, q, 0.48582341f);
  q = fma(t, q, -0.72064451f);
  q = fma(t, q, 1.44263934f);
  return fma(t, q, CLSHADE_CONVERT_REALV(e));
}

/* The built-in: a Newton-refined bit-level guess (4.7e-6 relative) was no faster here and
 * moved the peak of a 1e4-exponent highlight or spot by several times Fast's bound. */
static inline realv CLSHADE_FN(rsqrtv)(realv x) { return rsqrt(x); }

/* 2^y for y <= 0, as in math_precise.cl with the Taylor series cut at f^4 (relative error
 * below 6e-5). */
static inline realv CLSHADE_FN(exp2v)(realv y) {
  const realv yc = fmax(y, -126.0f);
  const realv k = rint(yc);
  const realv f = yc - k;
  realv p = fma(f, 9.6181291e-03f, 5.5504109e-02f);
  p = fma(f, p, 2.4022651e-01f);
  p = fma(f, p, 6.9314718e-01f);
  p = fma(f, p, 1.0f);
  const realv scale = CLSHADE_AS_REALV((CLSHADE_CONVERT_INTV(k) + 127) << 23);
  return (y < -126.0f) ? (realv)0.0f : p * scale;
}

/* x^p for x in [0, 1] and p >= 0, with 0^0 = 1 and 0^p = 0. */
static inline realv CLSHADE_FN(pow01)(realv x, realv p) {
  const realv r = CLSHADE_FN(exp2v)(p * CLSHADE_FN(log2v)(x));
  return (p == 0.0f) ? (realv)1.0f : (x == 0.0f) ? (realv)0.0f : r;
}
