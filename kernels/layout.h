/* What the host (C++) and the kernels (OpenCL C) must agree on: the memory layout of lights,
 * materials and the per-dispatch values, and the numbers that name light kinds, attenuation
 * forms, specular models, power classes and flags. host/lib/pack.cpp static_asserts every size
 * and offset below. Each real-valued struct exists twice: with float members for the float32
 * precision modes and with double members for Precision::Reference. */
#ifndef CLSHADE_LAYOUT_H
#define CLSHADE_LAYOUT_H

#ifdef __OPENCL_C_VERSION__
typedef uint clshade_u32;
typedef ulong clshade_u64;
#else
#include <cstdint>
typedef std::uint32_t clshade_u32;
typedef std::uint64_t clshade_u64;
#endif

/* Light kinds (clshade_light.kind). A spot light is a positional light with a cone; a spot with
 * cutoff 180 has none and shades exactly as a point light. */
#define CLSHADE_LIGHT_DIRECTIONAL 0u
#define CLSHADE_LIGHT_POSITIONAL 1u

/* Attenuation forms: att = 1 / max(k_c + k_l d + k_q d^2, CLSHADE_ATT_DENOM_MIN) with the terms
 * that are zero left out (clshade_light.form). */
#define CLSHADE_ATT_GENERAL 0u
#define CLSHADE_ATT_NONE 1u      /* (1, 0, 0) */
#define CLSHADE_ATT_CONSTANT 2u  /* (k_c, 0, 0) */
#define CLSHADE_ATT_LINEAR 3u    /* (k_c, k_l, 0) */
#define CLSHADE_ATT_QUADRATIC 4u /* (0, 0, k_q) */

/* Specular models. */
#define CLSHADE_SPEC_NONE 0u /* no material has a specular colour */
#define CLSHADE_SPEC_PHONG 1u
#define CLSHADE_SPEC_BLINN 2u

/* What the specialised kernel knows about the shininess of the materials that have a specular
 * colour (CLSHADE_POW). Whatever the class, a work-item takes the same path for the same
 * samples, so every kernel computes the same bits (kernels/model.cl, power_kind). */
#define CLSHADE_POW_ANY 0u     /* any shininess */
#define CLSHADE_POW_INTEGER 1u /* integers up to CLSHADE_POW_MAX_INTEGER */
#define CLSHADE_POW_UNIFORM 2u /* one integer, CLSHADE_SHININESS, for every material */
#define CLSHADE_POW_MAX_INTEGER 256u

/* Flags (clshade_dispatch.flags). */
#define CLSHADE_FLAG_CLAMP 1u    /* clamp the beauty to [0, 1] */
#define CLSHADE_FLAG_SPECULAR 2u /* some material has a specular colour */
#define CLSHADE_FLAG_BLINN 4u    /* Blinn-Phong rather than Phong */
#define CLSHADE_FLAG_AMBIENT 8u  /* some light has an ambient colour of its own */
/* Samples that stay on the device are checked there (validate_samples): with REJECT, nothing is
 * shaded when some sample is NaN or infinite; with ZERO, those samples are shaded as 0. Host
 * samples are checked on the host, and these flags are not set. */
#define CLSHADE_FLAG_REJECT_NONFINITE 16u
#define CLSHADE_FLAG_ZERO_NONFINITE 32u

/* The state buffer the kernels share within one call: counts, then the work-items `shade` left
 * to `shade_general`, each as its index among the call's (tile_base / lanes + its global id), so
 * that dispatches sharing one state each shade only their own. */
#define CLSHADE_STATE_GENERAL 0u         /* work-items listed from CLSHADE_STATE_LIST on */
#define CLSHADE_STATE_NONFINITE 1u       /* shaded samples with a NaN or infinite input */
#define CLSHADE_STATE_FIRST_NONFINITE 2u /* the first of them (0xffffffff: none) */
#define CLSHADE_STATE_LIST 3u

/* Light groups: lights of one kind, attenuation form, cone and range, packed next to each other
 * (host/lib/light_model.cpp orders them). At most this many groups exist. */
#define CLSHADE_MAX_GROUPS 21u

/* The smallest attenuation denominator used: att = 1 / max(k_c + k_l d + k_q d^2, this). It
 * keeps a light exactly at a sample finite. host/lib/reference.cpp uses the same value. */
#define CLSHADE_ATT_DENOM_MIN 1.17549435e-38 /* FLT_MIN */

/* One light, as the kernels consume it; everything that does not vary per sample is computed
 * on the host (host/lib/pack.cpp):
 *   pos       point and spot lights, relative to the dispatch's origin
 *   dir       directional: the unit vector towards the light, -normalize(d);
 *             spot: the unit cone axis normalize(d); point: unused
 *   cos_cutoff  spot: cos(cutoff), exactly 0 at 90 and 1 at 0 degrees
 *   inv_range2  lights with a range R: 1 / R^2, capped at the largest finite value
 *   kind, form  CLSHADE_LIGHT_* and CLSHADE_ATT_*
 *   has_cone  a spot with cutoff < 180; has_ambient: its own ambient colour is not zero;
 *   has_range: a range is set */
#define CLSHADE_DEFINE_LIGHT(NAME, REAL)                    \
  typedef struct {                                          \
    REAL pos_x, pos_y, pos_z, cos_cutoff;                   \
    REAL dir_x, dir_y, dir_z, spot_exponent;                \
    REAL color_r, color_g, color_b, att_c;                  \
    REAL ambient_r, ambient_g, ambient_b, att_l;            \
    REAL att_q, inv_range2, reserved0, reserved1;           \
    clshade_u32 kind, form, has_cone, has_ambient;          \
    clshade_u32 has_range, reserved2, reserved3, reserved4; \
  } NAME

/* One material. Materials without a specular colour carry the shininess the host chose for
 * them (host/lib/pack.cpp), so that they never change which power path a work-item takes.
 * pow_fit_c1..c5: the polynomial of fast or precise for a non-integer shininess, of degree 3 to
 * CLSHADE_POW_FIT_TERMS (host/lib/power_fit.hpp, pow_split in kernels/model.cl), its terms
 * above its degree 0; all 0 where the power is taken another way, and in reference mode. */
#define CLSHADE_POW_FIT_TERMS 5
#define CLSHADE_DEFINE_MATERIAL(NAME, REAL)              \
  typedef struct {                                       \
    REAL ambient_r, ambient_g, ambient_b, shininess;     \
    REAL diffuse_r, diffuse_g, diffuse_b, pow_fit_c1;    \
    REAL specular_r, specular_g, specular_b, pow_fit_c2; \
    REAL emission_r, emission_g, emission_b, pow_fit_c3; \
    REAL pow_fit_c4, pow_fit_c5, reserved0, reserved1;   \
  } NAME

/* Values that are the same for every sample of a dispatch. The kernels shade the positions
 * minus `origin`, computed in REAL: the reference precision rebases float positions in double
 * on the device; the float precisions get positions already rebased and origin 0. */
#define CLSHADE_DEFINE_FRAME(NAME, REAL)                                  \
  typedef struct {                                                        \
    REAL eye_x, eye_y, eye_z, reserved0;                                  \
    REAL global_ambient_r, global_ambient_g, global_ambient_b, reserved1; \
    REAL origin_x, origin_y, origin_z, reserved2;                         \
  } NAME

CLSHADE_DEFINE_LIGHT(clshade_light_f32, float);
CLSHADE_DEFINE_MATERIAL(clshade_material_f32, float);
CLSHADE_DEFINE_FRAME(clshade_frame_f32, float);
#if !defined(__OPENCL_C_VERSION__) || defined(CLSHADE_REAL_IS_DOUBLE)
CLSHADE_DEFINE_LIGHT(clshade_light_f64, double);
CLSHADE_DEFINE_MATERIAL(clshade_material_f64, double);
CLSHADE_DEFINE_FRAME(clshade_frame_f64, double);
#endif

/* The integer values of one dispatch, passed by value. Group g of the packed lights is
 * [group_start[g], group_start[g + 1]). With culling (tile_shift > 0) the samples come in tiles
 * of 2^tile_shift and tile t evaluates, for group g, the lights
 * tile_lights[tile_starts[t (group_count + 1) + g] .. tile_starts[t (group_count + 1) + g + 1]).
 * tile_base is the index of the dispatch's first sample among the call's (in tile order when
 * culling), a multiple of the lanes. */
typedef struct {
  clshade_u64 count;
  clshade_u64 tile_base;
  clshade_u32 material_count, light_count, flags, group_count;
  clshade_u32 tile_shift, reserved0, reserved1, reserved2;
  clshade_u32 group_start[CLSHADE_MAX_GROUPS + 1u];
  clshade_u32 reserved3, reserved4;
} clshade_dispatch;

#endif /* CLSHADE_LAYOUT_H */
