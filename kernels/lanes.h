/* The lane types of one kernel shape: every value of the model holds CLSHADE_LANES samples
 * (1 for the scalar shape, 2 to 16 for the vector shape), in REAL (float, or double for the
 * reference precision). The model (model.cl) is written once against these names; which width
 * a device gets is the host's choice (host/lib/plan.cpp). */
#ifndef CLSHADE_LANES
#define CLSHADE_LANES 1
#endif
#define W CLSHADE_LANES

/* A work-item of the vector shape may take several blocks of W samples (CLSHADE_BLOCKS, 1 unless
 * the host asks for more): every light is evaluated for each block in turn, so that the blocks'
 * dependency chains lie side by side in the light loop. W stays the width of the model's values;
 * ITEM is the samples of one work-item. */
#ifndef CLSHADE_BLOCKS
#define CLSHADE_BLOCKS 1
#endif
#define BLOCKS CLSHADE_BLOCKS
#define ITEM (W * BLOCKS)

/* Every helper is inlined into its caller, whatever the compiler's cost model says: a work-item
 * is one straight loop body, and a call would keep its values in memory. */
#define CLSHADE_INLINE static inline __attribute__((always_inline))

/* The work of one work-item (samples.cl, SHADE_SAMPLES_IN_MODE) is a function that is not
 * inlined into its kernel where a work-item is several samples. PoCL 3.1 builds a kernel's
 * work-group function by inlining the kernel into two launchers, and keeps the kernel too, so
 * a body inlined into the kernel is optimised and compiled three times at the first launch;
 * called, once. Measured on PoCL 3.1, AVX2 (AMD EPYC, Zen 3), docs/PERFORMANCE.md: the first
 * launch of a specialised program (`clshade warm`) took 0.20 to 0.39 s instead of 0.50 to
 * 0.92, and the bench scene's kernels ran as fast as before (alternating runs). The scalar
 * shape (one sample per work-item, a GPU's) keeps it inlined: there a driver may vectorise
 * across work-items, which a call would stop. */
#if W > 1
#define CLSHADE_BODY static __attribute__((noinline))
#else
#define CLSHADE_BODY CLSHADE_INLINE
#endif

#define CLSHADE_CAT_(a, b) a##b
#define CLSHADE_CAT(a, b) CLSHADE_CAT_(a, b)

#ifdef CLSHADE_REAL_IS_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define REAL double
#define REAL_MAX DBL_MAX
#define REAL_MIN DBL_MIN
typedef clshade_light_f64 light_t;
typedef clshade_material_f64 material_t;
typedef clshade_frame_f64 frame_t;
#else
#define REAL float
#define REAL_MAX FLT_MAX
#define REAL_MIN FLT_MIN
typedef clshade_light_f32 light_t;
typedef clshade_material_f32 material_t;
typedef clshade_frame_f32 frame_t;
#endif

#ifdef CLSHADE_REAL_IS_DOUBLE
#define LANE_INT long /* the element of a lane mask: the size of REAL */
#else
#define LANE_INT int
#endif

#if W == 1
#define realv REAL
#ifdef CLSHADE_REAL_IS_DOUBLE
#define intv long
#define uintv ulong
#else
#define intv int
#define uintv uint
#endif
#define floatv float
#define ushortv ushort
#define ucharv uchar
#define uint32v uint
#define LOADV(ptr) ((ptr)[0])
#define STOREV(v, ptr) ((ptr)[0] = (v))
#define ANY(cond) (cond)
#define LANE0(v) (v)
#define AND_NOT(mask, off) ((mask) && !(off)) /* scalar comparisons give 0 or 1 */
/* Scalar comparisons give 0 or 1; vector ones 0 or -1. Masks are used only through select. */
#else
#define realv CLSHADE_CAT(REAL, W)
#ifdef CLSHADE_REAL_IS_DOUBLE /* lane masks have the element's size */
#define intv CLSHADE_CAT(long, W)
#define uintv CLSHADE_CAT(ulong, W)
#else
#define intv CLSHADE_CAT(int, W)
#define uintv CLSHADE_CAT(uint, W)
#endif
#define floatv CLSHADE_CAT(float, W)
#define ushortv CLSHADE_CAT(ushort, W)
#define ucharv CLSHADE_CAT(uchar, W)
#define uint32v CLSHADE_CAT(uint, W)
#define LOADV(ptr) CLSHADE_CAT(vload, W)(0, (ptr))
#define STOREV(v, ptr) CLSHADE_CAT(vstore, W)((v), 0, (ptr))
/* Some lane's sign bit set, from an or of the lanes where the compiler has one: the built-in
 * any() of PoCL 3.1 tests the lanes one at a time, with a branch each (about 50 instructions for
 * sixteen lanes, several times per work-item). */
#if defined(__has_builtin)
#if __has_builtin(__builtin_reduce_or)
#define ANY(cond) (__builtin_reduce_or(cond) < 0)
#endif
#endif
#ifndef ANY
#define ANY(cond) any(cond)
#endif
#define LANE0(v) ((v).s0)
#define AND_NOT(mask, off) ((mask) & ~(off)) /* vector comparisons give 0 or -1 */
#endif

#define AS_INTV(x) CLSHADE_CAT(as_, intv)(x)
#define AS_UINTV(x) CLSHADE_CAT(as_, uintv)(x)
#define AS_REALV(x) CLSHADE_CAT(as_, realv)(x)
#define AS_FLOATV(x) CLSHADE_CAT(as_, floatv)(x)
#define CONVERT_INTV(x) CLSHADE_CAT(convert_, intv)(x)
#define CONVERT_UINTV(x) CLSHADE_CAT(convert_, uintv)(x)
#define CONVERT_REALV(x) CLSHADE_CAT(convert_, realv)(x)
#define CONVERT_FLOATV(x) CLSHADE_CAT(convert_, floatv)(x)
#define CONVERT_USHORTV(x) CLSHADE_CAT(convert_, ushortv)(x)
#define CONVERT_UINT32V(x) CLSHADE_CAT(convert_, uint32v)(x)
#define SPLAT(x) ((realv)(REAL)(x))
#define ZERO SPLAT(0)
#define ONE SPLAT(1)

/* A colour per lane, and the few operations the model needs on it. */
typedef struct {
  realv r, g, b;
} rgbv;

CLSHADE_INLINE rgbv rgb_splat(const REAL r, const REAL g, const REAL b) {
  rgbv c;
  c.r = (realv)r;
  c.g = (realv)g;
  c.b = (realv)b;
  return c;
}
/* acc + w c for a colour c that is the same in every lane */
CLSHADE_INLINE rgbv rgb_fma(const realv w, const REAL r, const REAL g, const REAL b, rgbv acc) {
  acc.r = fma(w, (realv)r, acc.r);
  acc.g = fma(w, (realv)g, acc.g);
  acc.b = fma(w, (realv)b, acc.b);
  return acc;
}
CLSHADE_INLINE rgbv rgb_mul(const rgbv a, const rgbv b) {
  rgbv c;
  c.r = a.r * b.r;
  c.g = a.g * b.g;
  c.b = a.b * b.b;
  return c;
}
CLSHADE_INLINE rgbv rgb_add(const rgbv a, const rgbv b) {
  rgbv c;
  c.r = a.r + b.r;
  c.g = a.g + b.g;
  c.b = a.b + b.b;
  return c;
}
CLSHADE_INLINE rgbv rgb_min(const rgbv a, const REAL m) {
  rgbv c;
  c.r = fmin(a.r, m);
  c.g = fmin(a.g, m);
  c.b = fmin(a.b, m);
  return c;
}
CLSHADE_INLINE rgbv rgb_clamp01(const rgbv a) {
  rgbv c;
  c.r = clamp(a.r, (REAL)0, (REAL)1);
  c.g = clamp(a.g, (REAL)0, (REAL)1);
  c.b = clamp(a.b, (REAL)0, (REAL)1);
  return c;
}
/* keep ? a : 0 lane by lane; a select, never a product, so that 0 * inf is never formed */
CLSHADE_INLINE rgbv rgb_keep(const rgbv a, const intv keep) {
  rgbv c;
  c.r = keep ? a.r : ZERO;
  c.g = keep ? a.g : ZERO;
  c.b = keep ? a.b : ZERO;
  return c;
}
