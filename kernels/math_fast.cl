/* Transcendentals for Precision::Fast (for now the same as precise).
 * The built-in pow is avoided: on PoCL 3.1 its double-vector form returns wrong values where
 * the result underflows (pow(1e-3, 120) gave 1.3e-35 in a double8 lane), and it is slow. */
#ifndef CLSHADE_MATH_FAST_CL
#define CLSHADE_MATH_FAST_CL

/* x^p for x in [0, 1] and p >= 0, with 0^0 = 1 (see docs/NUMERICS.md). exp2(p log2 x) has a
 * relative error of about |p log2 x| ulp, which stays within the precision bound wherever the
 * result is above the bound's absolute floor. */
#define clshade_pow01(x, p) \
  (((p) == (REAL)0) ? (REAL)1 : ((x) == (REAL)0) ? (REAL)0 : exp2((p)*log2(x)))

#endif
