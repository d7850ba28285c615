/* The shading model for W samples per work-item (W == 1: one sample per work-item).
 * Expanded twice by shade.cl with W, realv, uintv, LOAD_F, LOAD_REALV, STORE_REALV and
 * KERNEL_NAME defined. The scalar mirror of every line is host/lib/reference.cpp; the model and
 * its edge-case policies are in docs/NUMERICS.md.
 *
 *   c = k_e + k_a c_a + sum_i att_i spot_i (k_a a_i + c_i (k_d max(0, n.L_i) + k_s S_i))
 *
 * The material factors do not depend on the light, so the loop accumulates light-weighted
 * colours and the material multiplies once per sample at the end.
 *
 * Specialisation (host/lib/features.cpp): with CLSHADE_SPECIALISED the host sorts the lights
 * into groups of one kind and attenuation form and passes the group sizes as defines; each
 * group is a loop whose light kind, attenuation form, cone, specular model and power are
 * compile-time constants, so everything a scene does not use folds away. Without it the same
 * function runs with the kind read from each light (the generic kernel). */

/* Gathers one material field for the W samples of this work-item (ids[] holds their indices). */
#define CLSHADE_GATHER(dst, field)                                      \
  do {                                                                  \
    for (int j_ = 0; j_ < W; ++j_) tmp_[j_] = materials[ids[j_]].field; \
    dst = LOAD_REALV(tmp_);                                             \
  } while (0)

/* Writes three realv channels to an interleaved RGB array at samples s .. s + W - 1, converted
 * to the storage type first (half storage: whole vectors at a time). */
#define CLSHADE_STORE_RGB(out, s, vr, vg, vb) \
  do {                                        \
    OUT_T r_[W], g_[W], b_[W];                \
    STORE_OUTV(TO_OUT(vr), r_);               \
    STORE_OUTV(TO_OUT(vg), g_);               \
    STORE_OUTV(TO_OUT(vb), b_);               \
    for (int j_ = 0; j_ < W; ++j_) {          \
      (out)[3 * ((s) + j_) + 0] = r_[j_];     \
      (out)[3 * ((s) + j_) + 1] = g_[j_];     \
      (out)[3 * ((s) + j_) + 2] = b_[j_];     \
    }                                         \
  } while (0)

/* What the light loop needs to know about the W samples of this work-item. */
typedef struct {
  realv vx, vy, vz; /* position */
  realv nx, ny, nz; /* unit normal, or 0 */
  realv ex, ey, ez; /* unit direction to the eye, or 0 */
  realv n_dot_e;
  realv shininess;
  uint int_shininess; /* the shininess when it is the same integer <= 256 in every lane */
  uintv shininess_u;  /* per lane, when every material's shininess is an integer <= 256 */
} CLSHADE_FN(sample_t);

typedef struct {
  realv amb_r, amb_g, amb_b; /* sum att spot a_i */
  realv dif_r, dif_g, dif_b; /* sum att spot max(0, n.L) c_i */
  realv spe_r, spe_g, spe_b; /* sum att spot S c_i */
} CLSHADE_FN(sums_t);

/* Adds one light's terms. kind, form, cone, spec and pow_mode are compile-time constants at
 * every call of the specialised kernel (CLSHADE_ATT_* and CLSHADE_SPEC_* in shade.cl). */
static inline void CLSHADE_FN(add_light)(__global const light_t* restrict light_ptr,
                                         const uint kind, const uint form, const int cone,
                                         const int ranged, const uint spec, const uint pow_mode,
                                         const CLSHADE_FN(sample_t) * smp,
                                         CLSHADE_FN(sums_t) * acc) {
  const light_t light = *light_ptr;
  realv lx, ly, lz, weight; /* unit direction to the light; att * spot */
  if (kind == CLSHADE_LIGHT_DIRECTIONAL) {
    lx = (realv)light.dir_x;
    ly = (realv)light.dir_y;
    lz = (realv)light.dir_z;
    weight = (realv)(REAL)1;
  } else {
    const realv wx = light.pos_x - smp->vx, wy = light.pos_y - smp->vy, wz = light.pos_z - smp->vz;
    realv dist2 = wx * wx + wy * wy + wz * wz;
    realv inv, dist;
    if (CLSHADE_ANY(dist2 < (REAL)CLSHADE_DIST2_LOW || dist2 > (REAL)CLSHADE_DIST2_HIGH)) {
      /* The square under- or overflows (a light 1e-30 or 1e20 away): scale the offset by its
       * largest component first, as for the normal. Rare, so a branch for the whole group. */
      const realv big = fmax(fmax(fabs(wx), fabs(wy)), fabs(wz));
      const realv s = (big >= (REAL)CLSHADE_REAL_MIN) ? (REAL)1 / big : (realv)(REAL)0;
      const realv ux = wx * s, uy = wy * s, uz = wz * s;
      const realv u2 = ux * ux + uy * uy + uz * uz; /* in [1, 3], or 0 */
      const realv ui = (u2 > (REAL)0) ? rsqrt(u2) : (realv)(REAL)0;
      lx = ux * ui;
      ly = uy * ui;
      lz = uz * ui;
      dist = big * (u2 * ui);
      dist2 = dist * dist; /* may still over- or underflow; the forms below allow for it */
      inv = (dist > (REAL)0) ? (REAL)1 / dist : (realv)(REAL)0;
    } else {
      /* A light exactly at the sample has no direction: L = 0, so only its ambient term and
       * (without a cone) counts. */
      inv = (dist2 > (REAL)0) ? CLSHADE_FN(rsqrtv)(dist2) : (realv)(REAL)0;
      dist = dist2 * inv;
      lx = wx * inv;
      ly = wy * inv;
      lz = wz * inv;
    }
    /* att = 1 / max(k_c + k_l d + k_q d^2, CLSHADE_ATT_DENOM_MIN) in every form. */
    if (form == CLSHADE_ATT_NONE) {
      weight = (realv)(REAL)1;
    } else if (form == CLSHADE_ATT_CONSTANT) {
      weight = (realv)((REAL)1 / fmax(light.att_c, (REAL)CLSHADE_ATT_DENOM_MIN));
    } else if (form == CLSHADE_ATT_QUADRATIC) {
      /* 1 / (k_q d^2) = inv^2 / k_q: no division per sample. */
      const REAL max_att = (REAL)1 / (REAL)CLSHADE_ATT_DENOM_MIN;
      const realv q = inv * inv * ((REAL)1 / light.att_q);
      weight = (dist2 > (REAL)0) ? fmin(q, max_att) : (realv)max_att;
    } else {
      /* (k_q d) d, not k_q d^2: with k_q = 0 an overflowing d^2 must not make 0 * inf. */
      const realv denom = (form == CLSHADE_ATT_LINEAR)
                              ? light.att_c + light.att_l * dist
                              : light.att_c + light.att_l * dist + (light.att_q * dist) * dist;
      weight = (REAL)1 / fmax(denom, (REAL)CLSHADE_ATT_DENOM_MIN);
    }
    if (ranged) {
      /* The range window clamp(1 - (d / R)^4, 0, 1)^2, from d^2 / R^2: exactly 0 at and beyond
       * the range (an overflowed d^2 gives 1 - inf, clamped to 0), 1 at d = 0. */
      const realv t = dist2 * light.inv_range2;
      const realv w = fmax((REAL)1 - t * t, (REAL)0);
      weight *= w * w;
    }
    if (cone) {
      /* cos of the angle between the cone axis and the ray from the light to the sample;
       * capped at 1 so that rounding never lets light through a 0-degree cone. */
      const realv cs = fmin(-(lx * light.dir_x + ly * light.dir_y + lz * light.dir_z), (REAL)1);
      const realv base = fmax(cs, (REAL)0);
      const REAL f = light.spot_exponent;
      realv inside;
      if (f <= (REAL)256 && f == floor(f)) {
        CLSHADE_POWI(inside, base, (uint)f);
      } else {
        inside = CLSHADE_FN(pow01)(base, (realv)f);
      }
      weight *= (cs > light.cos_cutoff) ? inside : (realv)(REAL)0;
    }
  }
  const realv n_dot_l = smp->nx * lx + smp->ny * ly + smp->nz * lz;
  const realv lit_weight = (n_dot_l > (REAL)0) ? weight : (realv)(REAL)0;
  if (light.has_ambient) {
    acc->amb_r += weight * light.ambient_r;
    acc->amb_g += weight * light.ambient_g;
    acc->amb_b += weight * light.ambient_b;
  }
  const realv wd = lit_weight * n_dot_l;
  acc->dif_r += wd * light.color_r;
  acc->dif_g += wd * light.color_g;
  acc->dif_b += wd * light.color_b;
  if (spec != CLSHADE_SPEC_NONE) {
    realv x;
    if (spec == CLSHADE_SPEC_BLINN) {
      /* n.h with h = (L + e) / |L + e|, from the components of L + e: where the light is
       * nearly behind the sample as seen from the eye (L ~ -e), 1 + 2 L.e + 1 and n.L + n.e
       * would cancel; the sum of the vectors does not. L or e is 0 for a light or an eye at
       * the sample; both 0 gives h = 0 and no highlight. */
      const realv hx = lx + smp->ex, hy = ly + smp->ey, hz = lz + smp->ez;
      const realv h2 = hx * hx + hy * hy + hz * hz;
      x = (h2 > (REAL)0) ? (smp->nx * hx + smp->ny * hy + smp->nz * hz) * CLSHADE_FN(rsqrtv)(h2)
                         : (realv)(REAL)0;
    } else {
      /* R.e with R = 2 (n.L) n - L. */
      const realv l_dot_e = lx * smp->ex + ly * smp->ey + lz * smp->ez;
      x = (REAL)2 * n_dot_l * smp->n_dot_e - l_dot_e;
    }
    x = clamp(x, (REAL)0, (REAL)1);
    realv power;
    if (smp->int_shininess <= 256u) {
      CLSHADE_POWI(power, x, smp->int_shininess);
    } else if (pow_mode == CLSHADE_POW_INTEGER) {
      CLSHADE_POWI_LANES(power, x, smp->shininess_u);
    } else {
      power = CLSHADE_FN(pow01)(x, smp->shininess);
    }
    const realv ws = lit_weight * power;
    acc->spe_r += ws * light.color_r;
    acc->spe_g += ws * light.color_g;
    acc->spe_b += ws * light.color_b;
  }
}

__kernel void KERNEL_NAME(
    const ulong first, const ulong count, __global const IN_T* restrict px,
    __global const IN_T* restrict py, __global const IN_T* restrict pz,
    __global const IN_T* restrict nx_in, __global const IN_T* restrict ny_in,
    __global const IN_T* restrict nz_in, __global const uint* restrict material_u32,
    __global const ushort* restrict material_u16, __global const uchar* restrict mask,
    const uint material_count, __global const material_t* restrict materials,
    const uint light_count, __global const light_t* restrict lights, const frame_t frame,
    const uint flags, __global OUT_T* restrict out_rgb, __global OUT_T* restrict out_ambient,
    __global OUT_T* restrict out_diffuse, __global OUT_T* restrict out_specular,
    __global const uint* restrict tile_starts, __global const uint* restrict tile_lights,
    const ulong tile_base, const uint tile_shift) {
  const ulong local_first = (ulong)get_global_id(0) * W;
  /* The global size is padded to a whole number of work-groups; the host hands the vector
   * kernel only whole groups of W samples and the scalar kernel the rest. */
  if (local_first >= count) return;
  const ulong s = first + local_first;

  /* Background only (a G-buffer's sky): nothing to shade, the outputs are 0. */
  if (mask) {
    uint any_ = 0u;
    for (int j = 0; j < W; ++j) any_ |= mask[s + j];
    if (any_ == 0u) {
      const realv zero = (realv)(REAL)0;
      CLSHADE_STORE_RGB(out_rgb, s, zero, zero, zero);
      if (out_ambient) CLSHADE_STORE_RGB(out_ambient, s, zero, zero, zero);
      if (out_diffuse) CLSHADE_STORE_RGB(out_diffuse, s, zero, zero, zero);
      if (out_specular) CLSHADE_STORE_RGB(out_specular, s, zero, zero, zero);
      return;
    }
  }

  /* Position and normal. The normal is scaled by its largest component before normalising, so
   * that neither squaring a huge component overflows nor squaring a tiny one underflows; a zero
   * normal stays zero (no diffuse, no specular). */
  const realv vx = LOAD_F(px + s), vy = LOAD_F(py + s), vz = LOAD_F(pz + s);
  realv nx = LOAD_F(nx_in + s), ny = LOAD_F(ny_in + s), nz = LOAD_F(nz_in + s);
  {
    const realv big = fmax(fmax(fabs(nx), fabs(ny)), fabs(nz));
    /* Below the smallest normal 1 / big would overflow on devices that keep denormals. */
    const realv scale = (big >= (REAL)CLSHADE_REAL_MIN) ? (REAL)1 / big : (realv)(REAL)0;
    nx *= scale;
    ny *= scale;
    nz *= scale;
    const realv len2 = nx * nx + ny * ny + nz * nz;
    const realv inv = (len2 > (REAL)0) ? rsqrt(len2) : (realv)(REAL)0;
    nx *= inv;
    ny *= inv;
    nz *= inv;
  }

  /* Direction to the eye; zero when the eye is exactly at the sample. */
  realv ex = frame.eye_x - vx, ey = frame.eye_y - vy, ez = frame.eye_z - vz;
  {
    const realv len2 = ex * ex + ey * ey + ez * ez;
    const realv inv = (len2 > (REAL)0) ? rsqrt(len2) : (realv)(REAL)0;
    ex *= inv;
    ey *= inv;
    ez *= inv;
  }
  const realv n_dot_e = nx * ex + ny * ey + nz * ez;

  /* Material of each sample; indices beyond the table are clamped (the host rejects them
   * before dispatch, this only guarantees that the device never reads out of bounds). */
  uint ids[W];
  int one_material = 1;
  if (material_u32 || material_u16) {
    for (int j = 0; j < W; ++j) {
      const uint id = material_u32 ? material_u32[s + j] : (uint)material_u16[s + j];
      ids[j] = min(id, material_count - 1u);
    }
    for (int j = 1; j < W; ++j) one_material &= ids[j] == ids[0];
  } else {
    ids[0] = 0u;
  }
  realv ka_r, ka_g, ka_b, kd_r, kd_g, kd_b, ks_r, ks_g, ks_b, ke_r, ke_g, ke_b, shininess;
  /* A shininess that is the same integer up to 256 in every lane takes repeated squaring. */
  uint int_shininess = 0xffffffffu;
  if (one_material) {
    /* The common case (one material, or a region of one): broadcast instead of gathering. */
    const material_t m = materials[ids[0]];
    ka_r = (realv)m.ambient_r;
    ka_g = (realv)m.ambient_g;
    ka_b = (realv)m.ambient_b;
    kd_r = (realv)m.diffuse_r;
    kd_g = (realv)m.diffuse_g;
    kd_b = (realv)m.diffuse_b;
    ks_r = (realv)m.specular_r;
    ks_g = (realv)m.specular_g;
    ks_b = (realv)m.specular_b;
    ke_r = (realv)m.emission_r;
    ke_g = (realv)m.emission_g;
    ke_b = (realv)m.emission_b;
    shininess = (realv)m.shininess;
    if (m.shininess <= (REAL)256 && m.shininess == floor(m.shininess))
      int_shininess = (uint)m.shininess;
  } else {
    REAL tmp_[W];
    CLSHADE_GATHER(ka_r, ambient_r);
    CLSHADE_GATHER(ka_g, ambient_g);
    CLSHADE_GATHER(ka_b, ambient_b);
    CLSHADE_GATHER(kd_r, diffuse_r);
    CLSHADE_GATHER(kd_g, diffuse_g);
    CLSHADE_GATHER(kd_b, diffuse_b);
    CLSHADE_GATHER(ks_r, specular_r);
    CLSHADE_GATHER(ks_g, specular_g);
    CLSHADE_GATHER(ks_b, specular_b);
    CLSHADE_GATHER(ke_r, emission_r);
    CLSHADE_GATHER(ke_g, emission_g);
    CLSHADE_GATHER(ke_b, emission_b);
    CLSHADE_GATHER(shininess, shininess);
  }

  CLSHADE_FN(sample_t) smp;
  smp.vx = vx;
  smp.vy = vy;
  smp.vz = vz;
  smp.nx = nx;
  smp.ny = ny;
  smp.nz = nz;
  smp.ex = ex;
  smp.ey = ey;
  smp.ez = ez;
  smp.n_dot_e = n_dot_e;
  smp.shininess = shininess;
  smp.int_shininess = int_shininess;
  smp.shininess_u = CLSHADE_CAT(convert_, uintv)(shininess);
  CLSHADE_FN(sums_t) acc;
  acc.amb_r = acc.amb_g = acc.amb_b = (realv)(REAL)0;
  acc.dif_r = acc.dif_g = acc.dif_b = (realv)(REAL)0;
  acc.spe_r = acc.spe_g = acc.spe_b = (realv)(REAL)0;

  /* Light culling (host/lib/cull.cpp): the samples come in tiles of 2^tile_shift, and tile t
   * evaluates, for each light group g, the lights tile_lights[tile_starts[t (G + 1) + g] ..
   * tile_starts[t (G + 1) + g + 1]). The W samples of a work-item always share a tile. Without
   * culling (no tile_starts) every light is evaluated. */
  const int culled = tile_starts != 0;
  const ulong tile_row =
      culled ? ((tile_base + s) >> tile_shift) * (ulong)(CLSHADE_GROUP_COUNT + 1u) : 0ul;
#ifdef CLSHADE_SPECIALISED
  (void)light_count;
  (void)flags;
  /* One loop per group of lights, in the order the host packed them (host/lib/features.cpp). */
#define CLSHADE_GROUP(group, count, offset, kind, form, cone, ranged)                         \
  {                                                                                           \
    const uint begin_ = culled ? tile_starts[tile_row + (group)] : (offset);                  \
    const uint end_ = culled ? tile_starts[tile_row + (group) + 1u] : (offset) + (count);     \
    for (uint k_ = begin_; k_ < end_; ++k_) {                                                 \
      const uint li = culled ? tile_lights[k_] : k_;                                          \
      CLSHADE_FN(add_light)                                                                   \
      (lights + li, (kind), (form), (cone), (ranged), CLSHADE_SPEC, CLSHADE_POW, &smp, &acc); \
    }                                                                                         \
  }
  CLSHADE_LIGHT_GROUPS(CLSHADE_GROUP)
#undef CLSHADE_GROUP
#else
  /* Generic: the kind, cone and range come from each light, the rest from the flags. */
  const uint spec = (flags & CLSHADE_FLAG_SPECULAR) == 0u ? CLSHADE_SPEC_NONE
                    : (flags & CLSHADE_FLAG_BLINN) != 0u  ? CLSHADE_SPEC_BLINN
                                                          : CLSHADE_SPEC_PHONG;
  const uint begin = culled ? tile_starts[tile_row] : 0u;
  const uint end = culled ? tile_starts[tile_row + 1u] : light_count;
  for (uint k = begin; k < end; ++k) {
    const uint li = culled ? tile_lights[k] : k;
    const uint kind = lights[li].type;
    const int cone = lights[li].has_cone != 0u;
    const int ranged = lights[li].has_range != 0u;
    if (kind == CLSHADE_LIGHT_DIRECTIONAL) {
      CLSHADE_FN(add_light)
      (lights + li, CLSHADE_LIGHT_DIRECTIONAL, CLSHADE_ATT_GENERAL, 0, 0, spec, CLSHADE_POW_ANY,
       &smp, &acc);
    } else {
      CLSHADE_FN(add_light)
      (lights + li, CLSHADE_LIGHT_POINT, CLSHADE_ATT_GENERAL, cone, ranged, spec, CLSHADE_POW_ANY,
       &smp, &acc);
    }
  }
#endif
  realv amb_r = acc.amb_r, amb_g = acc.amb_g, amb_b = acc.amb_b;
  realv dif_r = acc.dif_r, dif_g = acc.dif_g, dif_b = acc.dif_b;
  realv spe_r = acc.spe_r, spe_g = acc.spe_g, spe_b = acc.spe_b;

  /* The sums are finite before the material multiplies them: a zero material factor times an
   * overflowed sum would otherwise be NaN. */
  amb_r = fmin(amb_r, REAL_MAX);
  amb_g = fmin(amb_g, REAL_MAX);
  amb_b = fmin(amb_b, REAL_MAX);
  dif_r = fmin(dif_r, REAL_MAX);
  dif_g = fmin(dif_g, REAL_MAX);
  dif_b = fmin(dif_b, REAL_MAX);
  spe_r = fmin(spe_r, REAL_MAX);
  spe_g = fmin(spe_g, REAL_MAX);
  spe_b = fmin(spe_b, REAL_MAX);
  realv a_r = ke_r + ka_r * (frame.global_ambient_r + amb_r);
  realv a_g = ke_g + ka_g * (frame.global_ambient_g + amb_g);
  realv a_b = ke_b + ka_b * (frame.global_ambient_b + amb_b);
  realv d_r = kd_r * dif_r, d_g = kd_g * dif_g, d_b = kd_b * dif_b;
  realv s_r = ks_r * spe_r, s_g = ks_g * spe_g, s_b = ks_b * spe_b;

  if (mask) {
    REAL keep_[W];
    for (int j = 0; j < W; ++j) keep_[j] = mask[s + j] ? (REAL)1 : (REAL)0;
    const realv keep = LOAD_REALV(keep_);
    /* Selecting, not multiplying: 0 times a background sample's infinity would be NaN. */
    const realv zero = (realv)(REAL)0;
    a_r = (keep > (REAL)0) ? a_r : zero;
    a_g = (keep > (REAL)0) ? a_g : zero;
    a_b = (keep > (REAL)0) ? a_b : zero;
    d_r = (keep > (REAL)0) ? d_r : zero;
    d_g = (keep > (REAL)0) ? d_g : zero;
    d_b = (keep > (REAL)0) ? d_b : zero;
    s_r = (keep > (REAL)0) ? s_r : zero;
    s_g = (keep > (REAL)0) ? s_g : zero;
    s_b = (keep > (REAL)0) ? s_b : zero;
  }

  realv c_r = a_r + d_r + s_r, c_g = a_g + d_g + s_g, c_b = a_b + d_b + s_b;
  if (flags & CLSHADE_FLAG_CLAMP) {
    c_r = clamp(c_r, (REAL)0, (REAL)1);
    c_g = clamp(c_g, (REAL)0, (REAL)1);
    c_b = clamp(c_b, (REAL)0, (REAL)1);
  }
  CLSHADE_STORE_RGB(out_rgb, s, c_r, c_g, c_b);
  if (out_ambient) CLSHADE_STORE_RGB(out_ambient, s, a_r, a_g, a_b);
  if (out_diffuse) CLSHADE_STORE_RGB(out_diffuse, s, d_r, d_g, d_b);
  if (out_specular) CLSHADE_STORE_RGB(out_specular, s, s_r, s_g, s_b);
}

#undef CLSHADE_GATHER
#undef CLSHADE_STORE_RGB
