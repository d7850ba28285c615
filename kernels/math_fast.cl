/* Arithmetic of Precision::Fast: the range reductions of math_precise.cl with cheaper
 * approximations and no divisions. Each function's error over its whole input range is measured
 * by tests/math_test.cpp (docs/NUMERICS.md). */

#ifdef CLSHADE_HAVE_ESTIMATES
/* The reciprocal square root keeps its Newton step: it normalises the light direction, whose
 * error a power p multiplies by p. */
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) {
  const realv y = rsqrt_estimate(x);
  return y * fma(-0.5f * x * y, y, 1.5f);
}
/* The attenuation's reciprocal is the bare estimate: its error (below 1.5 * 2^-12, 2^-14 with
 * AVX-512) scales a light's terms and no power multiplies it, so a sum of such terms keeps
 * that relative error, within the fast bound. Measured with clshade-bench on PoCL 3.1, AVX2
 * (AMD EPYC, Zen 3), the bench scene at p = 32, four alternating rounds, together with the
 * denominator's two multiply-adds (model.cl): fast's kernel 38.1 ms to 30.7 ms (medians of the
 * rounds' medians), precise's 37.8 to 33.1 ms. */
CLSHADE_INLINE realv clshade_recip_att(const realv x) { return recip_estimate(x); }
#else
CLSHADE_INLINE realv clshade_rsqrt_nr(const realv x) { return rsqrt(x); }
CLSHADE_INLINE realv clshade_recip_att(const realv x) { return 1.0f / x; }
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
