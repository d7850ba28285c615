/* Arithmetic of Precision::Precise and Precision::Reference: reciprocals, square roots, exp2
 * and log2 (model.cl raises to powers with them).
 * Each function's error over its whole input range is measured by tests/math_test.cpp and
 * documented in docs/NUMERICS.md.
 * float: exp2 and log2 are polynomials that LLVM vectorises (PoCL's built-in float pow is slow,
 * and its double-vector pow is wrong where the result underflows: pow(1e-3, 120) gave 1.3e-35 in
 * a double8 lane); the per-light reciprocal and reciprocal square root are the hardware
 * estimates refined by one Newton step where the device has them (estimates.cl), a few ulp.
 * double: the built-ins, accurate to a few ulp there. */

#ifdef CLSHADE_REAL_IS_DOUBLE

CLSHADE_INLINE realv clshade_log2(const realv x) { return log2(x); }
CLSHADE_INLINE realv clshade_exp2(const realv y) { return exp2(y); }
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) { return rsqrt(x); }
CLSHADE_INLINE realv clshade_recip_att(const realv x) { return (REAL)1 / x; }

#else

#ifdef CLSHADE_HAVE_ESTIMATES
/* One Newton step each: the relative error e of the estimate becomes about 1.5 e^2 (rsqrt) and
 * e^2 (recip), below 2^-22 with a 12-bit estimate. Both need a positive normal x. */
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) {
  const realv y = rsqrt_estimate(x);
  return y * fma(-0.5f * x * y, y, 1.5f);
}
CLSHADE_INLINE realv clshade_recip_att(const realv x) {
  const realv y = recip_estimate(x);
  return fma(y, fma(-x, y, 1.0f), y);
}
#else
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) { return rsqrt(x); }
CLSHADE_INLINE realv clshade_recip_att(const realv x) { return 1.0f / x; }
#endif

/* log2(x) for positive normal x: x = m 2^e with m in [sqrt(1/2), sqrt(2)], then
 * log2(m) = t q(t), t = m - 1, with q a degree-8 polynomial fitted to log2(1 + t) / t for
 * relative error (8.5e-8 with its float coefficients, before the evaluation's roundings). The
 * factor t keeps the error relative near x = 1. No division: the series of atanh((m - 1) /
 * (m + 1)) this replaces waited on a reciprocal and its Newton step before its first term, and
 * the whole of log2 is on a light's dependency chain. q by Estrin's scheme, its leading term
 * last. */
CLSHADE_INLINE realv clshade_log2(const realv x) {
  intv e;
  const realv m = clshade_split_sqrt2(x, &e);
  const realv t = m - 1.0f;
  const realv t2 = t * t;
  const realv t4 = t2 * t2;
  const realv r0 = fma(t2, fma(t, 2.879866362e-01f, -3.607227206e-01f),
                       fma(t, 4.809091687e-01f, -7.213470936e-01f));
  const realv r1 = fma(t2, fma(t, 1.317700297e-01f, -2.094813436e-01f),
                       fma(t, 2.145772874e-01f, -2.385580242e-01f));
  const realv q = fma(t, fma(t4, r1, r0), 1.442695022e+00f);
  return fma(t, q, CONVERT_REALV(e));
}

/* 2^y for y <= 0 (the only range clshade needs): y = k + f with k = rint(y), |f| <= 1/2,
 * 2^f by its Taylor series to f^7 (truncation below 5e-9), 2^k by building the exponent
 * bits. Results below 2^-126 are flushed to 0.
 *
 * Both polynomials are evaluated by Estrin's scheme (pairs of terms, then pairs of pairs), but
 * for the leading term, added last in one rounding as Horner's rule ends: four dependent
 * multiply-adds where Horner's rule chains seven, at 1.0e-7 relative error against Horner's
 * 7.0e-8 (docs/NUMERICS.md). A light's arithmetic is one long dependency chain, and on a CPU the
 * work-items of a work-group do not overlap enough of it. */
CLSHADE_INLINE realv clshade_exp2(const realv y) {
  const realv yc = fmax(y, -126.0f);
  const realv k = clshade_round_small(yc);
  const realv f = yc - k;
  /* (ln 2)^n / n! for n = 7 .. 0 */
  const realv f2 = f * f;
  const realv a1 = fma(f, 2.4022651e-01f, 6.9314718e-01f);
  const realv a2 = fma(f, 9.6181291e-03f, 5.5504109e-02f);
  const realv a3 = fma(f, 1.5403530e-04f, 1.3333558e-03f);
  const realv r = fma(f2 * f2, fma(f2, 1.5252734e-05f, a3), fma(f2, a2, a1));
  const realv p = fma(f, r, 1.0f); /* 1 + f r in one rounding, as Horner's rule ends */
  const realv scale = AS_REALV((CONVERT_INTV(k) + 127) << 23);
  return (y < -126.0f) ? ZERO : p * scale;
}

#endif

/* The accurate reciprocal square root, for what is normalised once per sample. */
CLSHADE_INLINE realv clshade_rsqrt(const realv x) { return rsqrt(x); }
