/* Entry points of the shading program. The host builds it with
 *   -DCLSHADE_VECTOR_WIDTH=<2|4|8|16>   samples per work-item of the vector-shaped kernel
 *   -DCLSHADE_PRECISION=<0|1|2>         reference (double), precise, fast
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
#else
#define REAL float
typedef clshade_light_f32 light_t;
typedef clshade_material_f32 material_t;
typedef clshade_frame_f32 frame_t;
#define REAL_MAX FLT_MAX
#endif

#define CLSHADE_CAT_(a, b) a##b
#define CLSHADE_CAT(a, b) CLSHADE_CAT_(a, b)

#if CLSHADE_PRECISION == CLSHADE_PRECISION_FAST
#include "math_fast.cl"
#else
#include "math_precise.cl"
#endif

/* Vector shape. */
#define W CLSHADE_VECTOR_WIDTH
#define realv CLSHADE_CAT(REAL, W)
#define uintv CLSHADE_CAT(uint, W)
#define LOAD_F(ptr) CLSHADE_CAT(convert_, realv)(CLSHADE_CAT(vload, W)(0, (ptr)))
#define LOAD_REALV(ptr) CLSHADE_CAT(vload, W)(0, (ptr))
#define STORE_REALV(v, ptr) CLSHADE_CAT(vstore, W)((v), 0, (ptr))
#define KERNEL_NAME shade_samples_vector
#include "shade_body.cl"
#undef W
#undef realv
#undef uintv
#undef LOAD_F
#undef LOAD_REALV
#undef STORE_REALV
#undef KERNEL_NAME

/* Scalar shape. */
#define W 1
#define realv REAL
#define uintv uint
#define LOAD_F(ptr) ((REAL)(ptr)[0])
#define LOAD_REALV(ptr) ((ptr)[0])
#define STORE_REALV(v, ptr) ((ptr)[0] = (v))
#define KERNEL_NAME shade_samples_scalar
#include "shade_body.cl"
