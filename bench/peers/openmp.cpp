// The multi-threaded float peer: what a competent C++ programmer writes for the CPU. Blocks of
// samples are spread over the cores with OpenMP; within a block the light loop is outside and
// the sample loop inside, so the sample loop is straight-line code that the compiler puts in
// SIMD lanes (with -ffast-math, glibc's vector powf). Built with -O3 -march=native
// -mprefer-vector-width=512 -ffast-math.
#include <omp.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>

#include "peers.hpp"

namespace clshade::bench {
namespace {

constexpr std::size_t kBlock = 256;

// One array per value and channel: GCC vectorises loops over such arrays, but gives up on
// `amb[c][j]` indexed by an inner channel loop.
struct Block {
  float nx[kBlock], ny[kBlock], nz[kBlock];
  float vx[kBlock], vy[kBlock], vz[kBlock];
  float ex[kBlock], ey[kBlock], ez[kBlock], n_dot_e[kBlock];
  float amb_r[kBlock], amb_g[kBlock], amb_b[kBlock];
  float dif_r[kBlock], dif_g[kBlock], dif_b[kBlock];
  float spe_r[kBlock], spe_g[kBlock], spe_b[kBlock];
};

// x^p for x <= 1 as exp2(p log2 x), with glibc's vector exp2f and log2f. It is called outside
// any branch because those have no masked form (GCC keeps a call under a select scalar), and
// its argument stays above 2^-126 because glibc's vector powf, exp2f and log2f finish lanes
// that underflow or take denormals with a scalar call each, which for a specular power is most
// lanes. The floors change the result by less than 2^-126; x^0 stays 1.
inline float pow01(float x, float p) {
  return std::exp2(std::fmax(p * std::log2(std::fmax(x, 1e-30f)), -126.0f));
}

template <LightType kType, bool kBlinn>
void accumulate(const HostScene& s, const HostLight& l, Block& b, std::size_t n) {
  // Copies, so the compiler need not fear that the stores to b change them.
  const float p = s.shininess;
  const float px = l.pos[0], py = l.pos[1], pz = l.pos[2];
  const float dx = l.dir[0], dy = l.dir[1], dz = l.dir[2];
  const float kc = l.att_c, kl = l.att_l, kq = l.att_q;
  const float cos_cutoff = l.cos_cutoff, exponent = l.exponent;
  const float cr = l.color[0], cg = l.color[1], cb = l.color[2];
  const float ar = l.ambient[0], ag = l.ambient[1], ab = l.ambient[2];
#pragma omp simd
  for (std::size_t j = 0; j < n; ++j) {
    float lx, ly, lz, weight = 1.0f;
    if constexpr (kType == LightType::Directional) {
      lx = dx;
      ly = dy;
      lz = dz;
    } else {
      const float wx = px - b.vx[j], wy = py - b.vy[j], wz = pz - b.vz[j];
      const float d2 = wx * wx + wy * wy + wz * wz;
      const float d = std::sqrt(d2);
      const float inv = d > 0.0f ? 1.0f / d : 0.0f;
      lx = wx * inv;
      ly = wy * inv;
      lz = wz * inv;
      weight = 1.0f / std::fmax(kc + kl * d + kq * d2, 1.17549435e-38f);
      if constexpr (kType == LightType::Spot) {
        const float cs = std::fmin(-(lx * dx + ly * dy + lz * dz), 1.0f);
        const float cone = pow01(cs, exponent);
        const float inside = cs > cos_cutoff ? 1.0f : 0.0f;  // multiplied, not selected: see pow01
        weight *= inside * cone;
      }
    }
    const float n_dot_l = b.nx[j] * lx + b.ny[j] * ly + b.nz[j] * lz;
    const float lit = n_dot_l > 0.0f ? weight : 0.0f;
    const float l_dot_e = lx * b.ex[j] + ly * b.ey[j] + lz * b.ez[j];
    float x;
    if constexpr (kBlinn) {
      const float h2 = 2.0f + 2.0f * l_dot_e;
      x = h2 > 0.0f ? (n_dot_l + b.n_dot_e[j]) / std::sqrt(h2) : 0.0f;
    } else {
      x = 2.0f * n_dot_l * b.n_dot_e[j] - l_dot_e;
    }
    x = std::fmin(std::fmax(x, 0.0f), 1.0f);
    const float spec = pow01(x, p);
    const float wd = lit * n_dot_l, ws = lit * spec;
    b.amb_r[j] += weight * ar;
    b.amb_g[j] += weight * ag;
    b.amb_b[j] += weight * ab;
    b.dif_r[j] += wd * cr;
    b.dif_g[j] += wd * cg;
    b.dif_b[j] += wd * cb;
    b.spe_r[j] += ws * cr;
    b.spe_g[j] += ws * cg;
    b.spe_b[j] += ws * cb;
  }
}

template <bool kBlinn>
void accumulate_light(const HostScene& s, const HostLight& l, Block& b, std::size_t n) {
  switch (l.type) {
    case LightType::Directional:
      return accumulate<LightType::Directional, kBlinn>(s, l, b, n);
    case LightType::Point:
      return accumulate<LightType::Point, kBlinn>(s, l, b, n);
    case LightType::Spot:
      if (l.has_cone) return accumulate<LightType::Spot, kBlinn>(s, l, b, n);
      return accumulate<LightType::Point, kBlinn>(s, l, b, n);
  }
}

void shade_block(const HostScene& s, const PlanarSamples& in, std::size_t first, std::size_t n,
                 float* rgb) {
  Block b;
  const float eye_x = s.eye[0], eye_y = s.eye[1], eye_z = s.eye[2];
#pragma omp simd
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = first + j;
    const float nx = in.nx[i], ny = in.ny[i], nz = in.nz[i];
    const float n2 = nx * nx + ny * ny + nz * nz;
    const float ninv = n2 > 0.0f ? 1.0f / std::sqrt(n2) : 0.0f;
    b.nx[j] = nx * ninv;
    b.ny[j] = ny * ninv;
    b.nz[j] = nz * ninv;
    b.vx[j] = in.px[i];
    b.vy[j] = in.py[i];
    b.vz[j] = in.pz[i];
    const float ex = eye_x - in.px[i], ey = eye_y - in.py[i], ez = eye_z - in.pz[i];
    const float e2 = ex * ex + ey * ey + ez * ez;
    const float einv = e2 > 0.0f ? 1.0f / std::sqrt(e2) : 0.0f;
    b.ex[j] = ex * einv;
    b.ey[j] = ey * einv;
    b.ez[j] = ez * einv;
    b.n_dot_e[j] = b.nx[j] * b.ex[j] + b.ny[j] * b.ey[j] + b.nz[j] * b.ez[j];
    b.amb_r[j] = b.amb_g[j] = b.amb_b[j] = 0.0f;
    b.dif_r[j] = b.dif_g[j] = b.dif_b[j] = 0.0f;
    b.spe_r[j] = b.spe_g[j] = b.spe_b[j] = 0.0f;
  }
  for (const HostLight& l : s.lights) {
    if (s.blinn)
      accumulate_light<true>(s, l, b, n);
    else
      accumulate_light<false>(s, l, b, n);
  }
  const float ke[3] = {s.ke[0], s.ke[1], s.ke[2]};
  const float ka[3] = {s.ka[0], s.ka[1], s.ka[2]};
  const float kd[3] = {s.kd[0], s.kd[1], s.kd[2]};
  const float ks[3] = {s.ks[0], s.ks[1], s.ks[2]};
  const float ga[3] = {s.global_ambient[0], s.global_ambient[1], s.global_ambient[2]};
  float* out = rgb + 3 * first;
#pragma omp simd
  for (std::size_t j = 0; j < n; ++j) {
    out[3 * j + 0] = ke[0] + ka[0] * (ga[0] + b.amb_r[j]) + kd[0] * b.dif_r[j] + ks[0] * b.spe_r[j];
    out[3 * j + 1] = ke[1] + ka[1] * (ga[1] + b.amb_g[j]) + kd[1] * b.dif_g[j] + ks[1] * b.spe_g[j];
    out[3 * j + 2] = ke[2] + ka[2] * (ga[2] + b.amb_b[j]) + kd[2] * b.dif_b[j] + ks[2] * b.spe_b[j];
  }
}

}  // namespace

void shade_openmp_float(const HostScene& s, const PlanarSamples& in, float* rgb) {
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>((in.count + kBlock - 1) / kBlock);
#pragma omp parallel
  {
    // Flush-to-zero and denormals-are-zero, as a -ffast-math program runs (and as clshade's
    // kernels run with -cl-denorms-are-zero): tiny specular terms would otherwise take a
    // microcode assist per instruction. Only for the peer's own threads and restored after,
    // so the reference and the other peers keep IEEE denormals.
    const unsigned saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040u);
    // Dynamic chunks: on a shared machine one thread is often descheduled for a while.
#pragma omp for schedule(dynamic, 16)
    for (std::ptrdiff_t k = 0; k < blocks; ++k) {
      const std::size_t first = static_cast<std::size_t>(k) * kBlock;
      shade_block(s, in, first, std::min(kBlock, in.count - first), rgb);
    }
    _mm_setcsr(saved);
  }
}

int openmp_threads() { return omp_get_max_threads(); }

const char* openmp_flags() {
  return "-O3 -march=native -mprefer-vector-width=512 -ffast-math -fopenmp";
}

}  // namespace clshade::bench
