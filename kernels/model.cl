/* The shading model, for the lanes of one work-item (lanes.h). host/lib/reference.cpp is its
 * double-precision mirror, written independently; docs/NUMERICS.md states the policies below.
 *
 *   c = k_e + k_a c_a + sum_i att_i spot_i (k_a a_i + c_i (k_d max(0, n.L_i) + k_s S_i))
 *
 * The material factors do not depend on the light, so the light loop accumulates light-weighted
 * colours (ambient, diffuse, specular) and finish() applies the material once per sample.
 *
 * A light is evaluated by add_light with its kind, attenuation form, cone, range, the specular
 * model and the power class as arguments: compile-time constants in the specialised kernel, so
 * that what a scene does not use folds away, and values read from the light in the generic one.
 * The arithmetic for a given light is the same either way, so both kernels compute the same
 * bits. */

/* What the light loop needs to know about the samples of this work-item. */
typedef struct {
  realv vx, vy, vz; /* position */
  realv nx, ny, nz; /* unit normal, or 0 */
  realv ex, ey, ez; /* unit direction to the eye, or 0 */
  realv rx, ry, rz; /* e reflected about the normal, 2 (n.e) n - e: Phong's R.e is L.r */
  realv shininess;
  uintv shininess_u;                /* per lane, for POWER_LANES */
  uint power_kind;                  /* POWER_* below */
  uint shininess_int;               /* POWER_UNIFORM: the exponent; POWER_SPLIT: its integer part */
  float fit[CLSHADE_POW_FIT_TERMS]; /* POWER_SPLIT: the material's pow_fit_c1 .. c5 */
} sample_t;

typedef struct {
  rgbv ambient;  /* sum att spot a_i */
  rgbv diffuse;  /* sum att spot max(0, n.L) c_i */
  rgbv specular; /* sum att spot S c_i */
} sums_t;

/* How a work-item raises x to the shininess: decided from its lanes alone, the same way in every
 * kernel, so that the generic and the specialised kernel take the same path. */
#define POWER_UNIFORM 0u /* one integer <= CLSHADE_POW_MAX_INTEGER in every lane */
#define POWER_LANES 1u   /* integers <= CLSHADE_POW_MAX_INTEGER, not all the same */
#define POWER_ANY 2u     /* exp2(p log2 x) */
#define POWER_SPLIT 3u   /* one non-integer shininess the host fitted: x^n q(x) (pow_split) */

/* x^n by repeated squaring, n <= CLSHADE_POW_MAX_INTEGER the same in every lane: about
 * 2 log2(n) multiplications, exact to a few ulp. Counted by bit position, not by shifting n
 * down, so that the trip count is known; unrolled by request, because PoCL builds programs with
 * loop unrolling off, and Clang then marks every loop without a pragma "do not unroll", which
 * the work-group compile obeys. Without it, whether a compile-time n became straight-line code
 * hung on how earlier passes reshaped the loop: measured with clshade-bench on PoCL 3.1, AVX2
 * (AMD EPYC, Zen 3), the bench scene at p = 32 ran at 0.81 to 0.96 G sample-lights/s with the
 * loop kept against 1.05 to 1.09 unrolled (docs/PERFORMANCE.md, 2026-12-18). */
CLSHADE_INLINE realv powi_uniform(const realv x, const uint n) {
  realv r = ONE, b = x;
#pragma unroll
  for (uint bit = 0u; bit < 9u; ++bit) {
    if ((n >> bit) == 0u) break;
    if ((n >> bit) & 1u) r *= b;
    b *= b;
  }
  return r;
}

/* x^p for x in [0, 1] and a non-integer p = n + f with the host's fit of
 * x^f (host/lib/power_fit.hpp): x^n by repeated squaring times q(x) = 1 + t (c1 + t (c2 + ...)),
 * t = x - 1, of degree 3 to 5, by Horner's rule from its highest term. The fit holds wherever
 * x^p >= 2^-20 to 2^-12 relative in fast, 2^-17 beyond the squarings' own error in precise, and
 * is exact at x = 1, and the host checked that q stays in [0, 1] on [0, 1]; 0^p = 0.
 * Multiplications only, where exp2(p log2 x) takes two range reductions and two polynomials.
 * The specialised kernel evaluates the terms of its shared shininess's fit (CLSHADE_SPLIT_DEGREE),
 * any other all five: the terms above a fit's degree are 0, and t 0 + 0 = +0 and t (+0) + c = c
 * exactly, so both give the same bits. */
#ifdef CLSHADE_SPLIT_DEGREE
#define SPLIT_TERMS CLSHADE_SPLIT_DEGREE
#else
#define SPLIT_TERMS CLSHADE_POW_FIT_TERMS
#endif
CLSHADE_INLINE realv pow_split(const realv x, const uint n, const float* c) {
  const realv t = x - ONE;
  realv h = (realv)c[SPLIT_TERMS - 1];
#pragma unroll
  for (int k = SPLIT_TERMS - 2; k >= 0; --k) h = fma(t, h, (realv)c[k]);
  const realv q = fma(t, h, ONE);
#ifdef CLSHADE_SPLIT_N
  return powi_uniform(x, CLSHADE_SPLIT_N) * q; /* the specialised kernel's: n is known */
#else
  return powi_uniform(x, n) * q;
#endif
}

/* The same products lane by lane, for exponents that differ between lanes. */
CLSHADE_INLINE realv powi_lanes(const realv x, const uintv n) {
  realv r = ONE, b = x;
  for (uint bit = 1u; bit <= CLSHADE_POW_MAX_INTEGER; bit <<= 1) {
    r = ((n & bit) != 0u) ? r * b : r;
    b *= b;
  }
  return r;
}

/* x^p for x in [0, 1] and p >= 0 from the precision's exp2 and log2, with 0^0 = 1 and
 * 0^p = 0 (docs/NUMERICS.md). The test of p is nested under the test of x: tested first, it is
 * the same for every light, and the compiler kept its mask across the light loop in bytes,
 * unpacking and repacking it for every light (about twenty instructions; 5% of precise's time at
 * p = 31.5). */
CLSHADE_INLINE realv clshade_pow01(const realv x, const realv p) {
  const realv r = clshade_exp2(p * clshade_log2(x));
  return (x == (REAL)0) ? ((p == (REAL)0) ? ONE : ZERO) : r;
}

CLSHADE_INLINE int is_small_integer(const REAL p) {
  return p <= (REAL)CLSHADE_POW_MAX_INTEGER && p == floor(p);
}

/* The power class of a work-item whose lanes have these shininesses; `pow_class` is what the
 * kernel was built to assume (CLSHADE_POW_*), which only removes paths that cannot occur. */
CLSHADE_INLINE uint power_kind(const realv shininess, const uint pow_class) {
  if (pow_class == CLSHADE_POW_UNIFORM) return POWER_UNIFORM;
  const int uniform = !ANY(shininess != (realv)LANE0(shininess));
  if (pow_class == CLSHADE_POW_INTEGER) return uniform ? POWER_UNIFORM : POWER_LANES;
  const int integer =
      !ANY((shininess > (REAL)CLSHADE_POW_MAX_INTEGER) | (shininess != floor(shininess)));
  return integer ? (uniform ? POWER_UNIFORM : POWER_LANES) : POWER_ANY;
}

CLSHADE_INLINE realv specular_power(const realv x, const sample_t* smp, const uint pow_class) {
#if defined(CLSHADE_SHININESS)
  if (pow_class == CLSHADE_POW_UNIFORM) return powi_uniform(x, CLSHADE_SHININESS);
#endif
  if (smp->power_kind == POWER_UNIFORM) return powi_uniform(x, smp->shininess_int);
#if CLSHADE_PRECISION != CLSHADE_PRECISION_REFERENCE
  if (pow_class == CLSHADE_POW_ANY && smp->power_kind == POWER_SPLIT)
    return pow_split(x, smp->shininess_int, smp->fit);
#endif
  if (pow_class != CLSHADE_POW_ANY || smp->power_kind == POWER_LANES)
    return powi_lanes(x, smp->shininess_u);
  return clshade_pow01(x, smp->shininess);
}

/* A power of two that brings a positive `big` to [1, 2) exactly ([2, 4) in the float range's
 * top octave), so that scaling by it rounds nothing; 0 below the smallest normal number. */
CLSHADE_INLINE realv clshade_scale_to_one(const realv big) {
#ifdef CLSHADE_REAL_IS_DOUBLE
  return (big >= REAL_MIN) ? (REAL)1 / big : ZERO;
#else
  const intv e = (AS_INTV(big) >> 23) & 0xff;
  return (e != 0) ? AS_REALV(max(254 - e, 1) << 23) : ZERO;
#endif
}

/* The samples of a work-item: position v (already relative to the origin), raw normal and the
 * eye. The normal is scaled towards unit size before normalising, so that neither squaring a
 * huge component overflows nor squaring a tiny one underflows; below the smallest normal float
 * the normal is zero (devices that keep denormals would overflow the scale). A zero normal stays
 * zero: no diffuse, no specular. The eye direction is zero when the eye is at the sample. */
CLSHADE_INLINE sample_t make_sample(const realv vx, const realv vy, const realv vz, realv nx,
                                    realv ny, realv nz, const frame_t* frame) {
  sample_t smp;
  smp.vx = vx;
  smp.vy = vy;
  smp.vz = vz;
  const realv scale = clshade_scale_to_one(fmax(fmax(fabs(nx), fabs(ny)), fabs(nz)));
  nx *= scale;
  ny *= scale;
  nz *= scale;
  const realv n2 = nx * nx + ny * ny + nz * nz;
  const realv ninv = (n2 > (REAL)0) ? clshade_rsqrt_nr(n2) : ZERO;
  smp.nx = nx * ninv;
  smp.ny = ny * ninv;
  smp.nz = nz * ninv;
  realv ex = frame->eye_x - vx, ey = frame->eye_y - vy, ez = frame->eye_z - vz;
  const realv e2 = ex * ex + ey * ey + ez * ez;
  const realv einv = (e2 > (REAL)0) ? clshade_rsqrt_nr(e2) : ZERO;
  smp.ex = ex * einv;
  smp.ey = ey * einv;
  smp.ez = ez * einv;
  const realv n_dot_e2 = (REAL)2 * (smp.nx * smp.ex + smp.ny * smp.ey + smp.nz * smp.ez);
  smp.rx = n_dot_e2 * smp.nx - smp.ex;
  smp.ry = n_dot_e2 * smp.ny - smp.ey;
  smp.rz = n_dot_e2 * smp.nz - smp.ez;
  return smp;
}

/* Where a positional light is, for the lanes: the offset a towards it (its direction is a * ai),
 * ai = 1 / |a|, the distance d, d^2 and 1 / d. */
typedef struct {
  realv ax, ay, az, ai, d, d2, inv_d;
} reach_t;

/* The squared distances the plain path takes: from 2^-100 (2^-1000 in double) to the largest
 * finite one. Below, a component's square may have been flushed to zero while the others were
 * not, which loses d^2's precision; where d^2 overflows, 1 / |a| is lost. The work-item is then
 * shaded again by the robust path. Above 2^100 every step of the plain path stays finite: the
 * attenuation's denominator is clamped to the largest float, the range window to 0.
 *
 * `far` tests both ends in one multiply-add per light: a term ai 2^78 (2^524 in double)
 * overflows where ai >= 2^50, d^2 <= 2^-100, and ai is NaN where d^2 is infinite (the
 * estimate's Newton step forms 0 * inf). The sum stays finite while every light of the lane is
 * in range; a few lights just outside 2^-50 may overflow it too, and take the robust path,
 * which is as accurate there. Where the built-in reciprocal square root gives 0 for an infinite
 * d^2, d = d^2 ai is NaN instead, and is added too. Measured on a plain PoCL kernel of the same
 * light loop (AVX2, AMD EPYC Zen 1): the integer test this replaced, a subtraction and an
 * unsigned maximum of d^2's bits, cost 5% with six colour sums and 13% with three, the
 * multiply-add 2% (docs/PERFORMANCE.md). */
#ifdef CLSHADE_REAL_IS_DOUBLE
#define REACH_FAR_SCALE 0x1p524
#else
#define REACH_FAR_SCALE 0x1p78f
#endif

/* The plain path: one reciprocal square root per light; `far` as above. */
CLSHADE_INLINE reach_t reach_plain(const realv wx, const realv wy, const realv wz, realv* far) {
  reach_t r;
  r.ax = wx;
  r.ay = wy;
  r.az = wz;
  r.d2 = wx * wx + wy * wy + wz * wz;
  r.ai = clshade_rsqrt_nr(r.d2);
  r.d = r.d2 * r.ai;
  r.inv_d = r.ai;
#ifdef CLSHADE_HAVE_ESTIMATES
  *far = fma(r.ai, (REAL)REACH_FAR_SCALE, *far);
#else
  *far = fma(r.ai, (REAL)REACH_FAR_SCALE, *far + r.d);
#endif
  return r;
}

/* The robust path, for lights 1e-30 or 1e20 away: the offset is scaled by its largest component
 * first, as the normal is, so that nothing under- or overflows before the direction is known. A
 * light exactly at the sample has no direction: a = 0, d = 0. */
CLSHADE_INLINE reach_t reach_robust(const realv wx, const realv wy, const realv wz) {
  reach_t r;
  const realv s = clshade_scale_to_one(fmax(fmax(fabs(wx), fabs(wy)), fabs(wz)));
  r.ax = wx * s;
  r.ay = wy * s;
  r.az = wz * s;
  const realv u2 = r.ax * r.ax + r.ay * r.ay + r.az * r.az; /* in [1, 48), or 0 */
  r.ai = (u2 > (REAL)0) ? clshade_rsqrt(u2) : ZERO;
  r.d = (s > (REAL)0) ? (u2 * r.ai) / s : ZERO; /* exact: s is a power of two */
  r.d2 = r.d * r.d; /* may still over- or underflow; the forms below allow for it */
  r.inv_d = (r.d > (REAL)0) ? (REAL)1 / r.d : ZERO;
  return r;
}

/* att = 1 / max(k_c + k_l d + k_q d^2, CLSHADE_ATT_DENOM_MIN) in the light's form. */
CLSHADE_INLINE realv attenuation(const light_t* light, const uint form, const reach_t* r,
                                 const int robust) {
  const REAL max_att = (REAL)1 / (REAL)CLSHADE_ATT_DENOM_MIN;
  if (form == CLSHADE_ATT_NONE) return ONE;
  if (form == CLSHADE_ATT_CONSTANT)
    return (realv)((REAL)1 / fmax(light->att_c, (REAL)CLSHADE_ATT_DENOM_MIN));
  if (form == CLSHADE_ATT_QUADRATIC) {
    /* 1 / (k_q d^2) = (1/d)^2 / k_q: no division per sample */
    const realv q = fmin(r->inv_d * r->inv_d * ((REAL)1 / light->att_q), max_att);
    /* A light at the sample (only the robust path sees one) gets the largest attenuation. */
    return robust ? ((r->d2 > (REAL)0) ? q : (realv)max_att) : q;
  }
  /* The robust path forms (k_q d) d, not k_q d^2: with k_q = 0 an overflowing d^2 must not make
   * 0 * inf. The plain path keeps its result only where d^2 is in [2^-100, 2^100] (reach_plain),
   * so it takes two multiply-adds. The denominator is kept finite, so that a reciprocal estimate
   * never meets infinity. */
  const realv lin = fma((realv)light->att_l, r->d, (realv)light->att_c);
  const realv denom =
      (form == CLSHADE_ATT_LINEAR)
          ? lin
          : (robust ? lin + (light->att_q * r->d) * r->d : fma((realv)light->att_q, r->d2, lin));
  const realv clamped = clamp(denom, (REAL)CLSHADE_ATT_DENOM_MIN, REAL_MAX);
  return robust ? (REAL)1 / clamped : clshade_recip_att(clamped);
}

/* Adds one light's terms to `acc`. kind, form, cone, ranged, spec and pow_class are compile-time
 * constants in the specialised kernel; robust selects reach_robust. */
CLSHADE_INLINE void add_light(__global const light_t* restrict light_ptr, const uint kind,
                              const uint form, const int cone, const int ranged, const uint spec,
                              const uint pow_class, const int ambient, const int robust,
                              const sample_t* smp, sums_t* acc, realv* far) {
  const light_t light = *light_ptr;
  realv ax, ay, az, ai, weight; /* the direction to the light is a * ai; weight is att * spot */
  if (kind == CLSHADE_LIGHT_DIRECTIONAL) {
    ax = (realv)light.dir_x;
    ay = (realv)light.dir_y;
    az = (realv)light.dir_z;
    ai = ONE;
    weight = ONE;
  } else {
    const realv wx = light.pos_x - smp->vx, wy = light.pos_y - smp->vy, wz = light.pos_z - smp->vz;
    const reach_t r = robust ? reach_robust(wx, wy, wz) : reach_plain(wx, wy, wz, far);
    ax = r.ax;
    ay = r.ay;
    az = r.az;
    ai = r.ai;
    weight = attenuation(&light, form, &r, robust);
    if (ranged) {
      /* The range window clamp(1 - (d / R)^4, 0, 1)^2, from d^2 / R^2: exactly 0 at and beyond
       * the range (an overflowed d^2 gives 1 - inf, clamped to 0), 1 at d = 0. */
      const realv t = r.d2 * light.inv_range2;
      const realv w = fmax((REAL)1 - t * t, (REAL)0);
      weight *= w * w;
    }
    if (cone) {
      /* cos of the angle between the cone axis and the ray from the light to the sample; capped
       * at 1 so that rounding never lets light through a 0-degree cone. */
      const realv cs =
          fmin(-(ax * light.dir_x + ay * light.dir_y + az * light.dir_z) * ai, (REAL)1);
      const realv base = fmax(cs, (REAL)0);
      const REAL f = light.spot_exponent;
      const realv inside =
          is_small_integer(f) ? powi_uniform(base, (uint)f) : clshade_pow01(base, (realv)f);
      weight *= (cs > light.cos_cutoff) ? inside : ZERO;
    }
  }
  const realv n_dot_l = (smp->nx * ax + smp->ny * ay + smp->nz * az) * ai;
  const realv lit = (n_dot_l > (REAL)0) ? weight : ZERO;
  if (ambient && light.has_ambient)
    acc->ambient = rgb_fma(weight, light.ambient_r, light.ambient_g, light.ambient_b, acc->ambient);
  acc->diffuse = rgb_fma(lit * n_dot_l, light.color_r, light.color_g, light.color_b, acc->diffuse);
  if (spec == CLSHADE_SPEC_NONE) return;
  realv x;
  if (spec == CLSHADE_SPEC_BLINN) {
    /* n.h with h = (L + e) / |L + e|, from the components of L + e: where the light is nearly
     * behind the sample as seen from the eye (L ~ -e), 1 + 2 L.e + 1 and n.L + n.e would
     * cancel; the sum of the vectors does not. L or e is 0 for a light or an eye at the sample;
     * both 0 gives h = 0 and no highlight. */
    const realv hx = fma(ax, ai, smp->ex), hy = fma(ay, ai, smp->ey), hz = fma(az, ai, smp->ez);
    const realv h2 = hx * hx + hy * hy + hz * hz;
    const realv hinv = robust ? clshade_rsqrt(h2) : clshade_rsqrt_nr(h2);
    x = (h2 > (REAL)0) ? (smp->nx * hx + smp->ny * hy + smp->nz * hz) * hinv : ZERO;
  } else {
    x = (smp->rx * ax + smp->ry * ay + smp->rz * az) * ai;
  }
  x = clamp(x, (REAL)0, (REAL)1);
  acc->specular = rgb_fma(lit * specular_power(x, smp, pow_class), light.color_r, light.color_g,
                          light.color_b, acc->specular);
}

/* The material's part, once per sample: c = k_e + k_a (c_a + A) + k_d D + k_s S. The sums are
 * made finite first: a zero material factor times an overflowed sum would otherwise be NaN. */
typedef struct {
  rgbv ambient, diffuse, specular, beauty;
} shaded_t;

CLSHADE_INLINE shaded_t finish(const sums_t* acc, const rgbv ka, const rgbv kd, const rgbv ks,
                               const rgbv ke, const frame_t* frame, const intv keep,
                               const int use_keep, const int clamp01) {
  shaded_t o;
  const rgbv ga =
      rgb_splat(frame->global_ambient_r, frame->global_ambient_g, frame->global_ambient_b);
  o.ambient = rgb_add(ke, rgb_mul(ka, rgb_add(ga, rgb_min(acc->ambient, REAL_MAX))));
  o.diffuse = rgb_mul(kd, rgb_min(acc->diffuse, REAL_MAX));
  o.specular = rgb_mul(ks, rgb_min(acc->specular, REAL_MAX));
  if (use_keep) {
    /* Background samples get 0: a select, since 0 times their infinity would be NaN. */
    o.ambient = rgb_keep(o.ambient, keep);
    o.diffuse = rgb_keep(o.diffuse, keep);
    o.specular = rgb_keep(o.specular, keep);
  }
  o.beauty = rgb_add(rgb_add(o.ambient, o.diffuse), o.specular);
  if (clamp01) o.beauty = rgb_clamp01(o.beauty);
  return o;
}
