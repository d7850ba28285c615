/* Transcendentals for Precision::Fast. */
#ifndef CLSHADE_MATH_FAST_CL
#define CLSHADE_MATH_FAST_CL

#define clshade_pow01(x, p) pow((x), (p))

#endif
