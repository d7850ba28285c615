/* Transcendentals for Precision::Precise and Precision::Reference: the built-in functions,
 * which are correctly rounded to a few ulp on every conformant device. */
#ifndef CLSHADE_MATH_PRECISE_CL
#define CLSHADE_MATH_PRECISE_CL

/* x^p for x in [0, 1] and p >= 0, with 0^0 = 1 (see docs/NUMERICS.md). */
#define clshade_pow01(x, p) pow((x), (p))

#endif
