/* Entry points of the shading program. The host builds it with
 *   -DCLSHADE_VECTOR_WIDTH=<2|4|8|16>   samples per work-item of the vector-shaped kernel
 *   -DCLSHADE_PRECISION=<0|1|2>         reference (double), precise, fast
 *   -DCLSHADE_HALF_STORAGE              positions, normals and outputs stored as 16-bit halves
 * and gets two kernels: shade_samples_vector (CLSHADE_VECTOR_WIDTH samples per work-item, for
 * CPU SIMD) and shade_samples_scalar (one sample per work-item, for GPUs and for the tail of the
 * vector kernel). Both expand the same body, shade_body.cl. */
#define CLSHADE_PRECISION_REFERENCE 0
#define CLSHADE_PRECISION_PRECISE 1
#define CLSHADE_PRECISION_FAST 2

#ifndef CLSHADE_PRECISION
#define CLSHADE_PRECISION CLSHADE_PRECISION_PRECISE
#endif
#ifndef CLSHADE_VECTOR_WIDTH
#define CLSHADE_VECTOR_WIDTH 16
#endif

#if CLSHADE_PRECISION == CLSHADE_PRECISION_REFERENCE
#define CLSHADE_REAL_IS_DOUBLE 1
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

#include "layout.h"

/* Specular model and power evaluation (CLSHADE_SPEC, CLSHADE_POW in the specialised kernel). */
#define CLSHADE_SPEC_NONE 0u
#define CLSHADE_SPEC_PHONG 1u
#define CLSHADE_SPEC_BLINN 2u
#define CLSHADE_POW_ANY 0u     /* repeated squaring when uniform and integer, else exp2/log2 */
#define CLSHADE_POW_INTEGER 1u /* every shininess is an integer <= 256: never exp2/log2 */

/* x^n lane by lane, for integer exponents n <= 256 that differ between lanes. */
#define CLSHADE_POWI_LANES(result, x, n)                      \
  do {                                                        \
    realv b_ = (x);                                           \
    (result) = (realv)(REAL)1;                                \
    for (uint bit_ = 1u; bit_ <= 256u; bit_ <<= 1) {          \
      (result) = (((n)&bit_) != 0u) ? (result)*b_ : (result); \
      b_ *= b_;                                               \
    }                                                         \
  } while (0)

/* Attenuation forms of a light group: 1 / max(k_c + k_l d + k_q d^2, CLSHADE_ATT_DENOM_MIN)
 * with the terms that are zero left out. */
#define CLSHADE_ATT_GENERAL 0u
#define CLSHADE_ATT_NONE 1u      /* (1, 0, 0) */
#define CLSHADE_ATT_CONSTANT 2u  /* (k_c, 0, 0) */
#define CLSHADE_ATT_LINEAR 3u    /* (k_c, k_l, 0) */
#define CLSHADE_ATT_QUADRATIC 4u /* (0, 0, k_q) */

/* The specialised kernel (host/lib/features.cpp) also gets
 *   CLSHADE_SPECIALISED, CLSHADE_SPEC, CLSHADE_POW, CLSHADE_GROUP_COUNT and
 *   CLSHADE_LIGHT_GROUPS(X) = X(group, count, offset, kind, form, cone, ranged) ... for each
 *   non-empty group of lights, in the order they are packed in the light buffer. */
#ifndef CLSHADE_GROUP_COUNT
#define CLSHADE_GROUP_COUNT 1u /* the generic kernel: one group of every light */
#endif

/* Flags (the `flags` kernel argument); must match host/lib/shader.cpp. */
#define CLSHADE_FLAG_BLINN 1u
#define CLSHADE_FLAG_CLAMP 2u
#define CLSHADE_FLAG_SPECULAR 4u /* some material has a non-zero specular colour */

#ifdef CLSHADE_REAL_IS_DOUBLE
#define REAL double
typedef clshade_light_f64 light_t;
typedef clshade_material_f64 material_t;
typedef clshade_frame_f64 frame_t;
#define REAL_MAX DBL_MAX
#define CLSHADE_REAL_MIN DBL_MIN
#else
#define REAL float
typedef clshade_light_f32 light_t;
typedef clshade_material_f32 material_t;
typedef clshade_frame_f32 frame_t;
#define REAL_MAX FLT_MAX
#define CLSHADE_REAL_MIN FLT_MIN
#endif

/* Squared distances outside [2^-100, 2^100] take the scaled path in add_light. */
#define CLSHADE_DIST2_LOW 7.88860905e-31
#define CLSHADE_DIST2_HIGH 1.26765060e30

#define CLSHADE_CAT_(a, b) a##b
#define CLSHADE_CAT(a, b) CLSHADE_CAT_(a, b)

/* x^n for a non-negative integer n by repeated squaring: about 2 log2(n) multiplications,
 * exact to a few ulp. Used whenever the exponent is an integer up to 256 in every lane. */
#define CLSHADE_POWI(result, x, n)            \
  do {                                        \
    realv b_ = (x);                           \
    (result) = (realv)(REAL)1;                \
    for (uint e_ = (n); e_ != 0u; e_ >>= 1) { \
      if (e_ & 1u) (result) *= b_;            \
      b_ *= b_;                               \
    }                                         \
  } while (0)

/* Function names carry the width, so each shape gets its own copy of the maths. (Names that
 * are built-ins, like log2, would be expanded: PoCL defines them as macros.) */
#define CLSHADE_FN(name) CLSHADE_CAT(CLSHADE_CAT(clshade_, name), CLSHADE_CAT(_w, W))
#define CLSHADE_AS_INTV(x) CLSHADE_CAT(as_, intv)(x)
#define CLSHADE_AS_REALV(x) CLSHADE_CAT(as_, realv)(x)
#define CLSHADE_AS_UINTV(x) CLSHADE_CAT(as_, uintv)(x)
#define CLSHADE_CONVERT_INTV(x) CLSHADE_CAT(convert_, intv)(x)
#define CLSHADE_CONVERT_REALV(x) CLSHADE_CAT(convert_, realv)(x)
/* Storage of positions, normals (IN_T) and outputs (OUT_T). Halves are only ever touched by
 * vload_half / vstore_half, which OpenCL 1.2 provides without cl_khr_fp16. */
#ifdef CLSHADE_HALF_STORAGE
#define IN_T ushort /* half bit patterns: see half.cl */
#define OUT_T ushort
#else
#define IN_T float
#define OUT_T REAL
#endif

/* Vector shape. */
#define W CLSHADE_VECTOR_WIDTH
#define realv CLSHADE_CAT(REAL, W)
#ifdef CLSHADE_REAL_IS_DOUBLE /* lane masks must match the element size */
#define uintv CLSHADE_CAT(ulong, W)
#define intv CLSHADE_CAT(long, W)
#else
#define uintv CLSHADE_CAT(uint, W)
#define intv CLSHADE_CAT(int, W)
#endif
#define ushortv CLSHADE_CAT(ushort, W)
#ifdef CLSHADE_HALF_STORAGE
#define LOAD_F(ptr) CLSHADE_FN(half_to_float)(CLSHADE_CAT(vload, W)(0, (ptr)))
#define TO_OUT(v) CLSHADE_FN(float_to_half)(v)
#define outv ushortv
#else
#define TO_OUT(v) (v)
#define outv realv
#define LOAD_F(ptr) CLSHADE_CAT(convert_, realv)(CLSHADE_CAT(vload, W)(0, (ptr)))
#endif
#define LOAD_REALV(ptr) CLSHADE_CAT(vload, W)(0, (ptr))
#define STORE_REALV(v, ptr) CLSHADE_CAT(vstore, W)((v), 0, (ptr))
#define STORE_OUTV(v, ptr) CLSHADE_CAT(vstore, W)((v), 0, (ptr))
#define CLSHADE_ANY(cond) any(cond)
#define KERNEL_NAME shade_samples_vector
#if CLSHADE_PRECISION == CLSHADE_PRECISION_FAST
#include "math_fast.cl"
#else
#include "math_precise.cl"
#endif
#ifdef CLSHADE_HALF_STORAGE
#include "half.cl"
#endif
#include "shade_body.cl"
#undef W
#undef realv
#undef uintv
#undef intv
#undef LOAD_F
#undef LOAD_REALV
#undef STORE_REALV
#undef STORE_OUTV
#undef ushortv
#undef outv
#undef TO_OUT
#undef CLSHADE_ANY
#undef KERNEL_NAME

/* Scalar shape. */
#define W 1
#define realv REAL
#define uintv uint
#define intv int
#define ushortv ushort
#ifdef CLSHADE_HALF_STORAGE
#define LOAD_F(ptr) CLSHADE_FN(half_to_float)((ptr)[0])
#define TO_OUT(v) CLSHADE_FN(float_to_half)(v)
#define outv ushortv
#else
#define LOAD_F(ptr) ((REAL)(ptr)[0])
#define TO_OUT(v) (v)
#define outv realv
#endif
#define LOAD_REALV(ptr) ((ptr)[0])
#define STORE_REALV(v, ptr) ((ptr)[0] = (v))
#define STORE_OUTV(v, ptr) ((ptr)[0] = (v))
#define CLSHADE_ANY(cond) (cond)
#define KERNEL_NAME shade_samples_scalar
#if CLSHADE_PRECISION == CLSHADE_PRECISION_FAST
#include "math_fast.cl"
#else
#include "math_precise.cl"
#endif
#ifdef CLSHADE_HALF_STORAGE
#include "half.cl"
#endif
#include "shade_body.cl"
