/* Memory layout of lights and materials, shared by the host (C++) and the kernels (OpenCL C).
 * The host fills arrays of these structs; the kernels read them from __constant or __global
 * memory. host/lib/shader.cpp static_asserts every size and offset below.
 * Each struct exists twice: with float members for the float32 precision modes and with double
 * members for Precision::Reference. */
#ifndef CLSHADE_LAYOUT_H
#define CLSHADE_LAYOUT_H

#ifdef __OPENCL_C_VERSION__
typedef uint clshade_u32;
#else
#include <cstdint>
typedef std::uint32_t clshade_u32;
#endif

/* Light types (clshade_light.type). */
#define CLSHADE_LIGHT_DIRECTIONAL 0u
#define CLSHADE_LIGHT_POINT 1u
#define CLSHADE_LIGHT_SPOT 2u

/* One light, as the kernels consume it: everything that does not vary per sample is
 * precomputed on the host (host/lib/shader.cpp, pack_lights).
 *   dir       directional: the unit vector towards the light, -normalize(d);
 *             spot: the unit cone axis normalize(d); point: unused
 *   cos_cutoff  spot: cos(cutoff), exactly 0 at 90 and 1 at 0 degrees
 *   has_cone  spot: 1 when cutoff < 180, 0 when the cone is off (spot factor 1)
 *   has_ambient  1 when the light's own ambient colour is not zero
 *   inv_range2 / has_range  point and spot lights with a range R: 1 / R^2 (capped at the
 *             largest finite value) and 1; the window is clamp(1 - (d^2 / R^2)^2, 0, 1)^2 */
#define CLSHADE_DEFINE_LIGHT(NAME, REAL)                    \
  typedef struct {                                          \
    REAL pos_x, pos_y, pos_z, cos_cutoff;                   \
    REAL dir_x, dir_y, dir_z, spot_exponent;                \
    REAL color_r, color_g, color_b, att_c;                  \
    REAL ambient_r, ambient_g, ambient_b, att_l;            \
    REAL att_q, inv_range2, reserved1, reserved2;           \
    clshade_u32 type, has_cone, has_ambient, has_range;     \
    clshade_u32 reserved5, reserved6, reserved7, reserved8; \
  } NAME

/* One material. */
#define CLSHADE_DEFINE_MATERIAL(NAME, REAL)             \
  typedef struct {                                      \
    REAL ambient_r, ambient_g, ambient_b, shininess;    \
    REAL diffuse_r, diffuse_g, diffuse_b, reserved0;    \
    REAL specular_r, specular_g, specular_b, reserved1; \
    REAL emission_r, emission_g, emission_b, reserved2; \
  } NAME

CLSHADE_DEFINE_LIGHT(clshade_light_f32, float);
CLSHADE_DEFINE_MATERIAL(clshade_material_f32, float);
#if !defined(__OPENCL_C_VERSION__) || defined(CLSHADE_REAL_IS_DOUBLE)
CLSHADE_DEFINE_LIGHT(clshade_light_f64, double);
CLSHADE_DEFINE_MATERIAL(clshade_material_f64, double);
#endif

/* Values that are the same for every sample, passed by value to the kernels. */
#define CLSHADE_DEFINE_FRAME(NAME, REAL)                                  \
  typedef struct {                                                        \
    REAL eye_x, eye_y, eye_z, reserved0;                                  \
    REAL global_ambient_r, global_ambient_g, global_ambient_b, reserved1; \
  } NAME

CLSHADE_DEFINE_FRAME(clshade_frame_f32, float);
#if !defined(__OPENCL_C_VERSION__) || defined(CLSHADE_REAL_IS_DOUBLE)
CLSHADE_DEFINE_FRAME(clshade_frame_f64, double);
#endif

/* The smallest attenuation denominator used: att = 1 / max(k_c + k_l d + k_q d^2, this). It
 * keeps a light exactly at a sample finite. Must match host/lib/reference.cpp. */
#define CLSHADE_ATT_DENOM_MIN 1.17549435e-38 /* FLT_MIN */

#endif /* CLSHADE_LAYOUT_H */
