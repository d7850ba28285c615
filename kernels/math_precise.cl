/* Transcendentals for Precision::Precise and Precision::Reference, expanded once per kernel
 * shape (see shade.cl for W, realv, intv and CLSHADE_FN).
 * float: exp2 and log2 are written out as polynomials that LLVM vectorises; PoCL's built-in
 * float pow is slow and its double-vector pow is wrong where the result underflows
 * (pow(1e-3, 120) gave 1.3e-35 in a double8 lane). Each function's error over its whole input
 * range is measured by tests/math_test.cpp and documented in docs/NUMERICS.md.
 * double: the built-in exp2 and log2, which are accurate to a few ulp there. */

#ifdef CLSHADE_REAL_IS_DOUBLE

static inline realv CLSHADE_FN(log2v)(realv x) { return log2(x); }
static inline realv CLSHADE_FN(exp2v)(realv y) { return exp2(y); }

#else

/* log2(x) for positive normal x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), then
 * log2(m) = 2/ln2 atanh(t), t = (m - 1)/(m + 1), |t| <= 0.1716, by its series to t^9
 * (truncation below 1e-9). */
static inline realv CLSHADE_FN(log2v)(realv x) {
  const intv bits = CLSHADE_AS_INTV(x);
  intv e = ((bits >> 23) & 0xff) - 127;
  realv m = CLSHADE_AS_REALV((bits & 0x007fffff) | 0x3f800000);
  const intv big = m > 1.41421356f;
  m = big ? m * 0.5f : m;
  e = big ? e + 1 : e;
  const realv t = (m - 1.0f) / (m + 1.0f);
  const realv t2 = t * t;
  /* 2/ln2 / (2k + 1) for k = 0 .. 4 */
  realv poly = fma(t2, 0.32059889f, 0.41219858f);
  poly = fma(t2, poly, 0.57707802f);
  poly = fma(t2, poly, 0.96179669f);
  poly = fma(t2, poly, 2.88539008f);
  return fma(t, poly, CLSHADE_CONVERT_REALV(e));
}

/* 2^y for y <= 0 (the only range clshade needs): y = k + f with k = rint(y), |f| <= 1/2,
 * 2^f by its Taylor series to f^7 (truncation below 5e-9), 2^k by building the exponent
 * bits. Results below 2^-126 are flushed to 0. */
static inline realv CLSHADE_FN(exp2v)(realv y) {
  const realv yc = fmax(y, -126.0f);
  const realv k = rint(yc);
  const realv f = yc - k;
  /* (ln 2)^n / n! for n = 7 .. 0 */
  realv p = fma(f, 1.5252734e-05f, 1.5403530e-04f);
  p = fma(f, p, 1.3333558e-03f);
  p = fma(f, p, 9.6181291e-03f);
  p = fma(f, p, 5.5504109e-02f);
  p = fma(f, p, 2.4022651e-01f);
  p = fma(f, p, 6.9314718e-01f);
  p = fma(f, p, 1.0f);
  const realv scale = CLSHADE_AS_REALV((CLSHADE_CONVERT_INTV(k) + 127) << 23);
  return (y < -126.0f) ? (realv)0.0f : p * scale;
}

#endif

static inline realv CLSHADE_FN(rsqrtv)(realv x) { return rsqrt(x); }

/* x^p for x in [0, 1] and p >= 0, with 0^0 = 1 and 0^p = 0 (docs/NUMERICS.md). */
static inline realv CLSHADE_FN(pow01)(realv x, realv p) {
  const realv r = CLSHADE_FN(exp2v)(p * CLSHADE_FN(log2v)(x));
  return (p == (REAL)0) ? (realv)(REAL)1 : (x == (REAL)0) ? (realv)(REAL)0 : r;
}
