// The single-threaded float peer: the model written the plain way, one sample at a time with a
// loop over the lights, as most C++ code that shades on the CPU is written.
#include <cmath>

#include "peers.hpp"

namespace clshade::bench {

void shade_scalar_float(const HostScene& s, const PlanarSamples& in, float* rgb) {
  for (std::size_t i = 0; i < in.count; ++i) {
    const float v[3] = {in.px[i], in.py[i], in.pz[i]};
    float n[3] = {in.nx[i], in.ny[i], in.nz[i]};
    const float nlen = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const float ninv = nlen > 0.0f ? 1.0f / nlen : 0.0f;
    for (float& c : n) c *= ninv;
    float e[3] = {s.eye[0] - v[0], s.eye[1] - v[1], s.eye[2] - v[2]};
    const float elen = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const float einv = elen > 0.0f ? 1.0f / elen : 0.0f;
    for (float& c : e) c *= einv;

    float amb[3] = {0, 0, 0}, dif[3] = {0, 0, 0}, spe[3] = {0, 0, 0};
    for (const HostLight& l : s.lights) {
      float L[3];
      float weight = 1.0f;
      if (l.type == LightType::Directional) {
        L[0] = l.dir[0];
        L[1] = l.dir[1];
        L[2] = l.dir[2];
      } else {
        const float w[3] = {l.pos[0] - v[0], l.pos[1] - v[1], l.pos[2] - v[2]};
        const float dist = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        const float inv = dist > 0.0f ? 1.0f / dist : 0.0f;
        for (int c = 0; c < 3; ++c) L[c] = w[c] * inv;
        weight =
            1.0f / std::fmax(l.att_c + l.att_l * dist + l.att_q * dist * dist, 1.17549435e-38f);
        if (l.has_cone) {
          const float cs = std::fmin(-(L[0] * l.dir[0] + L[1] * l.dir[1] + L[2] * l.dir[2]), 1.0f);
          weight *= cs <= l.cos_cutoff ? 0.0f : std::pow(cs, l.exponent);
        }
      }
      for (int c = 0; c < 3; ++c) amb[c] += weight * l.ambient[c];
      const float ndotl = n[0] * L[0] + n[1] * L[1] + n[2] * L[2];
      if (ndotl <= 0.0f) continue;
      float x;
      if (s.blinn) {
        float h[3] = {L[0] + e[0], L[1] + e[1], L[2] + e[2]};
        const float hlen = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        const float hinv = hlen > 0.0f ? 1.0f / hlen : 0.0f;
        x = (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) * hinv;
      } else {
        float r[3];
        for (int c = 0; c < 3; ++c) r[c] = 2.0f * ndotl * n[c] - L[c];
        x = r[0] * e[0] + r[1] * e[1] + r[2] * e[2];
      }
      x = std::fmin(std::fmax(x, 0.0f), 1.0f);
      const float spec = std::pow(x, s.shininess);
      for (int c = 0; c < 3; ++c) {
        dif[c] += weight * ndotl * l.color[c];
        spe[c] += weight * spec * l.color[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      rgb[3 * i + c] =
          s.ke[c] + s.ka[c] * (s.global_ambient[c] + amb[c]) + s.kd[c] * dif[c] + s.ks[c] * spe[c];
    }
  }
}

}  // namespace clshade::bench
