/* What the shading kernels share: how samples map to work-items, how they are loaded and stored,
 * and the loop over the lights; the model itself is model.cl. Each kernel is its own program
 * (shade.cl, shade_general.cl, validate_samples.cl), so that a new feature set compiles one
 * small program. The
 * host builds them with
 *   -DCLSHADE_LANES=<1|2|4|8|16>  samples per block: 1 is the scalar shape (one sample per
 *                                 work-item, for GPUs), more the vector shape (CPU SIMD); a
 *                                 dispatch is always a whole number of work-items (the host
 *                                 pads the tail of a call)
 *   -DCLSHADE_BLOCKS=<n>          blocks per work-item of the vector shape (1 if not given):
 *                                 the host's 32 samples per work-item are two blocks of 16
 *   -DCLSHADE_PRECISION=<0|1|2>   reference (double), precise, fast
 *   -DCLSHADE_HALF_STORAGE        positions, normals and outputs stored as 16-bit halves
 * and, for the specialised kernel (host/lib/plan.cpp), CLSHADE_SPECIALISED, CLSHADE_SPEC,
 * CLSHADE_POW (with CLSHADE_SHININESS for CLSHADE_POW_UNIFORM, and CLSHADE_SPLIT_N and
 * CLSHADE_SPLIT_DEGREE for one shared non-integer shininess the host fitted), CLSHADE_AMBIENT,
 * CLSHADE_GROUP_COUNT and CLSHADE_LIGHT_GROUPS(X) = X(group, kind, form, cone, ranged) for each
 * light group, in packing order. */
#ifndef CLSHADE_SAMPLES_CL
#define CLSHADE_SAMPLES_CL

#define CLSHADE_PRECISION_REFERENCE 0
#define CLSHADE_PRECISION_PRECISE 1
#define CLSHADE_PRECISION_FAST 2
#ifndef CLSHADE_PRECISION
#define CLSHADE_PRECISION CLSHADE_PRECISION_PRECISE
#endif
#if CLSHADE_PRECISION == CLSHADE_PRECISION_REFERENCE
#define CLSHADE_REAL_IS_DOUBLE 1
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

/* In this order: each file uses the ones before it. */
// clang-format off
#include "layout.h"
#include "lanes.h"
#include "estimates.cl"
// clang-format on
#if CLSHADE_PRECISION == CLSHADE_PRECISION_FAST
#include "math_fast.cl"
#else
#include "math_precise.cl"
#endif

/* Storage of positions and normals (IN_T) and outputs (OUT_T). Halves are ushort bit patterns
 * converted by half.cl, so no cl_khr_fp16 is needed. */
#ifdef CLSHADE_HALF_STORAGE
#include "half.cl"
#define IN_T ushort
#define OUT_T ushort
#define IN_LANES ushortv
#define TO_REALV(v) clshade_half_to_float(v)
#define TO_OUT(v) clshade_float_to_half(v)
#define OUT_LANES ushortv
#else
#define IN_T float
#define OUT_T REAL
#define IN_LANES floatv
#define TO_REALV(v) CONVERT_REALV(v)
#define TO_OUT(v) (v)
#define OUT_LANES realv
#endif

#include "model.cl"

/* Interleaved RGB of the work-item's samples, converted to the storage type first. */
#if (W == 8 || W == 16) && !defined(CLSHADE_HALF_STORAGE) && !defined(CLSHADE_REAL_IS_DOUBLE)
/* Eight samples' r, g, b as 24 interleaved floats, by shuffles and three vector stores. */
CLSHADE_INLINE void store_rgb8(__global float* restrict o, const float8 r, const float8 g,
                               const float8 b) {
  const float8 t0 = shuffle2(r, g, (uint8)(0, 8, 0, 1, 9, 0, 2, 10));
  const float8 t1 = shuffle2(r, g, (uint8)(0, 3, 11, 0, 4, 12, 0, 5));
  const float8 t2 = shuffle2(r, g, (uint8)(13, 0, 6, 14, 0, 7, 15, 0));
  vstore8(shuffle2(t0, b, (uint8)(0, 1, 8, 3, 4, 9, 6, 7)), 0, o);
  vstore8(shuffle2(t1, b, (uint8)(10, 1, 2, 11, 4, 5, 12, 7)), 0, o + 8);
  vstore8(shuffle2(t2, b, (uint8)(0, 13, 2, 3, 14, 5, 6, 15)), 0, o + 16);
}

#if W == 16 && defined(__AVX512F__) && __has_builtin(__builtin_ia32_vpermi2varps512)
/* Sixteen samples' r, g, b as 48 interleaved floats where a register holds sixteen: two
 * two-source permutes and one store per sixteen floats. Written as shuffles, the compiler merged
 * each pair into one three-source shuffle and built it from 128-bit pieces (about 70
 * instructions and twelve 16-byte stores); the permute builtin keeps the pairs. */
#define CLSHADE_STORE_RGB16 1
typedef float16 __attribute__((aligned(4))) clshade_float16_unaligned;
CLSHADE_INLINE float16 permute2(const float16 a, const int16 index, const float16 b) {
  return __builtin_ia32_vpermi2varps512(a, index, b); /* index < 16: a, else b */
}
CLSHADE_INLINE void store_rgb16(__global float* restrict o, const float16 r, const float16 g,
                                const float16 b) {
  __global clshade_float16_unaligned* v = (__global clshade_float16_unaligned*)o;
  v[0] = permute2(permute2(r, (int16)(0, 16, 0, 1, 17, 0, 2, 18, 0, 3, 19, 0, 4, 20, 0, 5), g),
                  (int16)(0, 1, 16, 3, 4, 17, 6, 7, 18, 9, 10, 19, 12, 13, 20, 15), b);
  v[1] = permute2(permute2(r, (int16)(21, 0, 6, 22, 0, 7, 23, 0, 8, 24, 0, 9, 25, 0, 10, 26), g),
                  (int16)(0, 21, 2, 3, 22, 5, 6, 23, 8, 9, 24, 11, 12, 25, 14, 15), b);
  v[2] = permute2(permute2(r, (int16)(0, 11, 27, 0, 12, 28, 0, 13, 29, 0, 14, 30, 0, 15, 31, 0), g),
                  (int16)(26, 1, 2, 27, 4, 5, 28, 7, 8, 29, 10, 11, 30, 13, 14, 31), b);
}
#endif

CLSHADE_INLINE void store_rgb(__global float* restrict out, const ulong s, const rgbv c) {
#if W == 8
  store_rgb8(out + 3 * s, c.r, c.g, c.b);
#elif defined(CLSHADE_STORE_RGB16)
  store_rgb16(out + 3 * s, c.r, c.g, c.b);
#else
  store_rgb8(out + 3 * s, c.r.lo, c.g.lo, c.b.lo);
  store_rgb8(out + 3 * s + 24, c.r.hi, c.g.hi, c.b.hi);
#endif
}
#else
CLSHADE_INLINE void store_rgb(__global OUT_T* restrict out, const ulong s, const rgbv c) {
  OUT_T r[W], g[W], b[W];
  STOREV(TO_OUT(c.r), r);
  STOREV(TO_OUT(c.g), g);
  STOREV(TO_OUT(c.b), b);
  __global OUT_T* o = out + 3 * s;
  for (uint j = 0; j < W; ++j) {
    o[3 * j] = r[j];
    o[3 * j + 1] = g[j];
    o[3 * j + 2] = b[j];
  }
}
#endif

#ifdef CLSHADE_SPECIALISED
#define SPEC_OF(flags) CLSHADE_SPEC
#define POW_CLASS CLSHADE_POW
#define AMBIENT_OF(flags) CLSHADE_AMBIENT
#define GROUP_COUNT(args) CLSHADE_GROUP_COUNT
/* A kernel of one light group whose power is the squarings of one integer (or that has no
 * specular term) takes its lights two to an iteration: two lights' dependency chains side by
 * side, which the compiler's scheduler interleaves (the same lights in the same order, so the
 * same sums). Measured with clshade-bench on PoCL 3.1, AVX2 (AMD EPYC, Zen 3), in alternating
 * runs: 3 to 5% faster at p = 32, for a work-group compile at the first launch about 0.1 s
 * longer. Not elsewhere, because the compile grows with the loop: done at p = 31.5 it gained 5%
 * but cost 0.2 s or more (exp2 and log2 double too), and for the default scene's three groups
 * the first launch took 1.4 s instead of 0.8. */
#if CLSHADE_GROUP_COUNT == 1 && \
    (CLSHADE_POW == CLSHADE_POW_UNIFORM || CLSHADE_SPEC == CLSHADE_SPEC_NONE)
#define CLSHADE_LIGHT_LOOP_UNROLL _Pragma("unroll 2")
#endif
#else
#define SPEC_OF(flags)                                        \
  (((flags)&CLSHADE_FLAG_SPECULAR) == 0u ? CLSHADE_SPEC_NONE  \
   : ((flags)&CLSHADE_FLAG_BLINN) != 0u  ? CLSHADE_SPEC_BLINN \
                                         : CLSHADE_SPEC_PHONG)
#define POW_CLASS CLSHADE_POW_ANY
#define AMBIENT_OF(flags) (((flags)&CLSHADE_FLAG_AMBIENT) != 0u)
#define GROUP_COUNT(args) ((args)->group_count)
#endif
#ifndef CLSHADE_LIGHT_LOOP_UNROLL
#define CLSHADE_LIGHT_LOOP_UNROLL
#endif

/* Each block of a work-item's samples in turn (lanes.h), unrolled. */
#define FOR_BLOCKS(b) _Pragma("unroll") for (uint b = 0u; b < (uint)BLOCKS; ++b)

/* Every light, group by group in packing order; with culling (tile_starts) only the tile's
 * lists. kind, form, cone and range come from each light, except in the specialised kernel's
 * plain pass, where each group's are compile-time constants. */
CLSHADE_INLINE void add_lights(__global const light_t* restrict lights,
                               __global const uint* restrict tile_starts,
                               __global const uint* restrict tile_lights, const ulong tile_row,
                               const clshade_dispatch* a, const int robust, const sample_t* smp,
                               sums_t* acc, realv* far) { /* smp, acc, far: one per block */
  const int culled = tile_starts != 0;
  const uint spec = SPEC_OF(a->flags);
  const int ambient = AMBIENT_OF(a->flags);
#ifdef CLSHADE_SPECIALISED
  if (!robust) {
#define CLSHADE_GROUP(g, kind, form, cone, ranged)                                          \
  {                                                                                         \
    const uint begin = culled ? tile_starts[tile_row + (g)] : a->group_start[g];            \
    const uint end = culled ? tile_starts[tile_row + (g) + 1u] : a->group_start[(g) + 1u];  \
    CLSHADE_LIGHT_LOOP_UNROLL for (uint k = begin; k < end; ++k) {                          \
      const uint li = culled ? tile_lights[k] : k;                                          \
      FOR_BLOCKS(b)                                                                         \
      add_light(lights + li, (kind), (form), (cone), (ranged), spec, POW_CLASS, ambient, 0, \
                smp + b, acc + b, far + b);                                                 \
    }                                                                                       \
  }
    CLSHADE_LIGHT_GROUPS(CLSHADE_GROUP)
#undef CLSHADE_GROUP
    return;
  }
#endif
  const uint groups = GROUP_COUNT(a);
  for (uint g = 0; g < groups; ++g) {
    const uint begin = culled ? tile_starts[tile_row + g] : a->group_start[g];
    const uint end = culled ? tile_starts[tile_row + g + 1u] : a->group_start[g + 1u];
    for (uint k = begin; k < end; ++k) {
      __global const light_t* light = lights + (culled ? tile_lights[k] : k);
      const uint kind = light->kind, form = light->form;
      const int cone = light->has_cone != 0u, ranged = light->has_range != 0u;
      FOR_BLOCKS(b) {
        if (robust)
          add_light(light, kind, form, cone, ranged, spec, POW_CLASS, ambient, 1, smp + b, acc + b,
                    far + b);
        else
          add_light(light, kind, form, cone, ranged, spec, POW_CLASS, ambient, 0, smp + b, acc + b,
                    far + b);
      }
    }
  }
}

/* How shade_samples treats a work-item. The plain kernel takes what nearly every work-item is:
 * one material, every light at a distance whose square float holds. It gives up on the others,
 * writing nothing, and lists them for shade_general, which takes any materials and, where a
 * light is 1e-30 or 1e20 away, the robust path. So the plain kernel carries neither's code:
 * registers and compile time go to the common case. */
#define MODE_PLAIN 0
#define MODE_GENERAL 1
#define MODE_ROBUST 2

/* 1 in the lanes whose position or normal is NaN or infinite (the exponent all ones). */
CLSHADE_INLINE intv nonfinite_lanes(const IN_LANES a, const IN_LANES b, const IN_LANES c) {
#ifdef CLSHADE_HALF_STORAGE
  const uintv m = 0x7c00u;
  return ((CONVERT_UINTV(a) & m) == m) | ((CONVERT_UINTV(b) & m) == m) |
         ((CONVERT_UINTV(c) & m) == m);
#else
  const uint32v m = 0x7f800000u;
  return CLSHADE_CAT(convert_, intv)(((CLSHADE_CAT(as_, uint32v)(a) & m) == m) |
                                     ((CLSHADE_CAT(as_, uint32v)(b) & m) == m) |
                                     ((CLSHADE_CAT(as_, uint32v)(c) & m) == m));
#endif
}

/* The lanes to shade (`keep`, where `use_keep`): the mask's, less the device samples found
 * non-finite on the device, which the general path shades as 0. Returns 0 when `mode` cannot
 * take the work-item. */
CLSHADE_INLINE int lane_keep(const clshade_dispatch* args, __global const IN_T* restrict px,
                             __global const IN_T* restrict py, __global const IN_T* restrict pz,
                             __global const IN_T* restrict nx_in,
                             __global const IN_T* restrict ny_in,
                             __global const IN_T* restrict nz_in,
                             __global const uchar* restrict mask,
                             __global const uint* restrict state, const ulong s, const int mode,
                             intv* keep, int* use_keep) {
  *keep = (intv)(-1);
  *use_keep = mask != 0;
  if (mask) {
#if W == 1
    *keep = mask[s] != 0;
#else
    *keep = CLSHADE_CAT(convert_, intv)(LOADV(mask + s)) != (intv)0;
#endif
  }
  if ((args->flags & CLSHADE_FLAG_ZERO_NONFINITE) && state[CLSHADE_STATE_NONFINITE] > 0u) {
    const intv bad = nonfinite_lanes(LOADV(px + s), LOADV(py + s), LOADV(pz + s)) |
                     nonfinite_lanes(LOADV(nx_in + s), LOADV(ny_in + s), LOADV(nz_in + s));
    if (ANY(bad)) {
      if (mode == MODE_PLAIN) return 0;
      *keep = AND_NOT(*keep, bad);
      *use_keep = 1;
    }
  }
  return 1;
}

/* The material factors of a work-item's lanes: one material read once, or lane by lane. */
typedef struct {
  rgbv ka, kd, ks, ke;
  realv shininess;
  REAL fit[CLSHADE_POW_FIT_TERMS]; /* the material's pow_fit_c*: one material only, else 0 */
} material_lanes_t;

CLSHADE_INLINE material_lanes_t lane_materials(__global const material_t* restrict materials,
                                               const uint32v id, const int one_material) {
  material_lanes_t k;
  if (one_material) {
    const material_t m = materials[LANE0(id)];
    k.ka = rgb_splat(m.ambient_r, m.ambient_g, m.ambient_b);
    k.kd = rgb_splat(m.diffuse_r, m.diffuse_g, m.diffuse_b);
    k.ks = rgb_splat(m.specular_r, m.specular_g, m.specular_b);
    k.ke = rgb_splat(m.emission_r, m.emission_g, m.emission_b);
    k.shininess = (realv)m.shininess;
    k.fit[0] = m.pow_fit_c1;
    k.fit[1] = m.pow_fit_c2;
    k.fit[2] = m.pow_fit_c3;
    k.fit[3] = m.pow_fit_c4;
    k.fit[4] = m.pow_fit_c5;
    return k;
  }
#pragma unroll
  for (uint j = 0; j < CLSHADE_POW_FIT_TERMS; ++j) k.fit[j] = (REAL)0;
  /* Lane by lane, in a loop kept rolled. */
  uint ids[W];
  STOREV(id, ids);
  REAL t[13][W];
  _Pragma("unroll 1") for (uint j = 0; j < W; ++j) {
    const material_t m = materials[ids[j]];
    t[0][j] = m.ambient_r;
    t[1][j] = m.ambient_g;
    t[2][j] = m.ambient_b;
    t[3][j] = m.diffuse_r;
    t[4][j] = m.diffuse_g;
    t[5][j] = m.diffuse_b;
    t[6][j] = m.specular_r;
    t[7][j] = m.specular_g;
    t[8][j] = m.specular_b;
    t[9][j] = m.emission_r;
    t[10][j] = m.emission_g;
    t[11][j] = m.emission_b;
    t[12][j] = m.shininess;
  }
  k.ka.r = LOADV(t[0]);
  k.ka.g = LOADV(t[1]);
  k.ka.b = LOADV(t[2]);
  k.kd.r = LOADV(t[3]);
  k.kd.g = LOADV(t[4]);
  k.kd.b = LOADV(t[5]);
  k.ks.r = LOADV(t[6]);
  k.ks.g = LOADV(t[7]);
  k.ks.b = LOADV(t[8]);
  k.ke.r = LOADV(t[9]);
  k.ke.g = LOADV(t[10]);
  k.ke.b = LOADV(t[11]);
  k.shininess = LOADV(t[12]);
  return k;
}

/* The beauty and whichever separate outputs the call asked for. */
CLSHADE_INLINE void store_outputs(__global OUT_T* restrict out_rgb,
                                  __global OUT_T* restrict out_ambient,
                                  __global OUT_T* restrict out_diffuse,
                                  __global OUT_T* restrict out_specular, const ulong s,
                                  const shaded_t* o) {
  store_rgb(out_rgb, s, o->beauty);
  if (out_ambient) store_rgb(out_ambient, s, o->ambient);
  if (out_diffuse) store_rgb(out_diffuse, s, o->diffuse);
  if (out_specular) store_rgb(out_specular, s, o->specular);
}

/* The buffers of a work-item's samples, materials, lights, light lists, outputs and the call's
 * `state` (laid out by CLSHADE_STATE_*, layout.h), in the order host/lib/dispatch.cpp binds
 * them after the dispatch and the frame. Only the kernels write `state`: the work-item's
 * functions take it const. */
#define BUFFER_PARAMETERS(state_const)                                                          \
  __global const IN_T *restrict px, __global const IN_T *restrict py,                           \
      __global const IN_T *restrict pz, __global const IN_T *restrict nx_in,                    \
      __global const IN_T *restrict ny_in, __global const IN_T *restrict nz_in,                 \
      __global const uint *restrict material_u32, __global const ushort *restrict material_u16, \
      __global const uchar *restrict mask, __global const material_t *restrict materials,       \
      __global const light_t *restrict lights, __global const uint *restrict tile_starts,       \
      __global const uint *restrict tile_lights, __global OUT_T *restrict out_rgb,              \
      __global OUT_T *restrict out_ambient, __global OUT_T *restrict out_diffuse,               \
      __global OUT_T *restrict out_specular, __global state_const uint *restrict state
#define BUFFER_ARGUMENTS                                                                \
  px, py, pz, nx_in, ny_in, nz_in, material_u32, material_u16, mask, materials, lights, \
      tile_starts, tile_lights, out_rgb, out_ambient, out_diffuse, out_specular, state

/* shade_samples' parameters but `mode`, as the kernels' wrappers below take them too. */
#define SAMPLES_PARAMETERS \
  const clshade_dispatch *args, const frame_t *frame_ptr, BUFFER_PARAMETERS(const), const ulong s
#define SAMPLES_ARGUMENTS args, frame_ptr, BUFFER_ARGUMENTS, s

/* Shades the ITEM samples from s, block by block, or returns 0 without writing anything when
 * `mode` cannot take one of its blocks. */
CLSHADE_INLINE int shade_samples(SAMPLES_PARAMETERS, const int mode) {
  const frame_t frame = *frame_ptr;
  intv keep[BLOCKS];
  int use_keep[BLOCKS];
  int background = 1;
  FOR_BLOCKS(b) {
    if (!lane_keep(args, px, py, pz, nx_in, ny_in, nz_in, mask, state, s + b * W, mode, keep + b,
                   use_keep + b))
      return 0;
    background = background && use_keep[b] && !ANY(keep[b]);
  }
  /* Background only (a G-buffer's sky): nothing to shade, the outputs are 0. */
  if (background) {
    shaded_t zero;
    zero.beauty = zero.ambient = zero.diffuse = zero.specular = rgb_splat(0, 0, 0);
    FOR_BLOCKS(b) store_outputs(out_rgb, out_ambient, out_diffuse, out_specular, s + b * W, &zero);
    return 1;
  }

  /* Material of each lane; indices beyond the table are clamped (the host rejects them before
   * dispatch; this only keeps the device from reading out of bounds). One material when every
   * lane of every block has the first lane's. */
  uint32v id[BLOCKS];
  FOR_BLOCKS(b) {
    id[b] = (uint32v)0u;
    if (material_u32)
      id[b] = min(LOADV(material_u32 + s + b * W), (uint32v)(args->material_count - 1u));
    else if (material_u16)
      id[b] = min(CONVERT_UINT32V(LOADV(material_u16 + s + b * W)),
                  (uint32v)(args->material_count - 1u));
  }
  int one_material = 1;
  FOR_BLOCKS(b) one_material = one_material && !ANY(id[b] != (uint32v)LANE0(id[0]));
  if (mode == MODE_PLAIN && !one_material) return 0;

  /* Without lights the sums stay 0 and the samples' geometry is never needed: the generic
   * kernel skips it as the specialised one, whose light loop is empty, does at compile time.
   * (The specialised kernel folds both tests below into the code without them.) */
  const int lit = GROUP_COUNT(args) != 0u;
  sample_t smp[BLOCKS];
  material_lanes_t k[BLOCKS];
  sums_t acc[BLOCKS];
  realv far[BLOCKS];
  FOR_BLOCKS(b) {
    const ulong sb = s + b * W;
    if (lit) {
      /* Positions relative to the dispatch's origin (0 except for the reference precision). */
      const realv vx = TO_REALV(LOADV(px + sb)) - frame.origin_x;
      const realv vy = TO_REALV(LOADV(py + sb)) - frame.origin_y;
      const realv vz = TO_REALV(LOADV(pz + sb)) - frame.origin_z;
      smp[b] = make_sample(vx, vy, vz, TO_REALV(LOADV(nx_in + sb)), TO_REALV(LOADV(ny_in + sb)),
                           TO_REALV(LOADV(nz_in + sb)), &frame);
    }
    /* One material: read once, for every block. */
    const int one = mode == MODE_PLAIN || one_material;
    k[b] = (b > 0 && one) ? k[0] : lane_materials(materials, id[b], one);
    smp[b].shininess = k[b].shininess;
    acc[b].ambient = acc[b].diffuse = acc[b].specular = rgb_splat(0, 0, 0);
    far[b] = ZERO;
    if (lit) {
      smp[b].power_kind = power_kind(smp[b].shininess, POW_CLASS);
      smp[b].shininess_int =
          smp[b].power_kind == POWER_UNIFORM ? (uint)LANE0(smp[b].shininess) : 0u;
      smp[b].shininess_u = CONVERT_UINTV(smp[b].shininess);
#if CLSHADE_PRECISION != CLSHADE_PRECISION_REFERENCE
      /* The host fitted this shininess for this precision (it never fits an integer one): the
       * lanes share one material, hence one non-integer exponent. */
      if (smp[b].power_kind == POWER_ANY && k[b].fit[0] != 0.0f) {
        smp[b].power_kind = POWER_SPLIT;
        smp[b].shininess_int = (uint)LANE0(smp[b].shininess);
#pragma unroll
        for (uint j = 0; j < CLSHADE_POW_FIT_TERMS; ++j) smp[b].fit[j] = k[b].fit[j];
      }
#endif
    }
  }
  if (lit) {
    /* Culling: the lanes of a work-item always share a tile (tiles hold whole work-groups). */
    const ulong tile_row =
        tile_starts ? ((args->tile_base + s) >> args->tile_shift) * (ulong)(GROUP_COUNT(args) + 1u)
                    : 0ul;
    const int robust = mode == MODE_ROBUST;
    add_lights(lights, tile_starts, tile_lights, tile_row, args, robust, smp, acc, far);
    /* Some lane has a light 1e-30 or 1e20 away (`far` is infinite or NaN): only the robust path
     * shades the work-item. */
    if (!robust) {
      int out_of_range = 0;
      FOR_BLOCKS(b) out_of_range = out_of_range || ANY(!(far[b] <= REAL_MAX));
      if (out_of_range) return 0;
    }
  }

  FOR_BLOCKS(b) {
    const shaded_t o = finish(acc + b, k[b].ka, k[b].kd, k[b].ks, k[b].ke, &frame, keep[b],
                              use_keep[b], (args->flags & CLSHADE_FLAG_CLAMP) != 0u);
    store_outputs(out_rgb, out_ambient, out_diffuse, out_specular, s + b * W, &o);
  }
  return 1;
}

/* The kernels' parameters, in the order host/lib/dispatch.cpp binds them. */
#define SHADE_PARAMETERS const clshade_dispatch args, const frame_t frame, BUFFER_PARAMETERS()
#define SHADE_ARGUMENTS &args, &frame, BUFFER_ARGUMENTS

/* A work-item's samples in one mode, as a function of its own (CLSHADE_BODY, lanes.h): the
 * mode a compile-time constant in each, as if inlined. */
#define SHADE_SAMPLES_IN_MODE(name, mode) \
  CLSHADE_BODY int name(SAMPLES_PARAMETERS) { return shade_samples(SAMPLES_ARGUMENTS, (mode)); }

/* Nothing is shaded when device samples were checked and rejected. */
#define REJECTED(args, state) \
  (((args).flags & CLSHADE_FLAG_REJECT_NONFINITE) && (state)[CLSHADE_STATE_NONFINITE] > 0u)

#endif /* CLSHADE_SAMPLES_CL */
