// The scalar reference: the shading model written straight from its definition, in double
// precision, one sample at a time. It is the ground truth the kernels are tested against, so it
// favours plainness over speed and shares no code with them.
#include "clshade/reference.hpp"

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <string>

#include "clshade/errors.hpp"
#include "validate.hpp"

namespace clshade {
namespace {

using glm::dvec3;

// The float minimum normal: the floor of the attenuation denominator, so a light exactly at the
// sample with no constant term stays finite.
constexpr double kFltMin = 1.17549435e-38;

dvec3 to_dvec3(const Vec3& v) {
  return dvec3(static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2]));
}

dvec3 to_dvec3(const DVec3& v) { return dvec3(v[0], v[1], v[2]); }

DVec3 to_array(const dvec3& v) { return DVec3{v.x, v.y, v.z}; }

// Zero stays zero (documented policy). Scaling by the largest component first keeps the squared
// length clear of overflow and underflow, so any finite non-zero length normalises.
dvec3 normalize_or_zero(const dvec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0) return dvec3(0.0);
  const dvec3 s = v / m;
  return s / glm::length(s);
}

// The range window (1 - (d/r)^4)^2 for a light of range r > 0 at distance d; 1 without a range.
// Exactly 0 from d = r on, tested before dividing: d / r reaches 1e83 for a subnormal range, and
// its fourth power would overflow. Below that, 1 - q^4 is evaluated in one of two forms, each
// within a few ulp: up to q = 1/2 directly (it is at least 15/16, so nothing cancels, and it is
// exactly 1 once q^4 is below half an ulp of 1); above, as (1 - q)(1 + q)(1 + q^2) with
// 1 - q = (r - d) / r, a subtraction that is exact for d in [r/2, r], so the window keeps its
// relative accuracy where it goes to 0. Both forms give exactly 15/16 at q = 1/2.
double range_window(double dist, float range) {
  if (!(range > 0.0f)) return 1.0;
  const double r = range;
  if (dist >= r) return 0.0;
  const double q = dist / r;
  double base = 0.0;
  if (q <= 0.5) {
    const double q2 = q * q;
    base = 1.0 - q2 * q2;
  } else {
    base = (r - dist) / r * (1.0 + q) * (1.0 + q * q);
  }
  return base * base;
}

// One light's contribution, before the per-light terms are summed.
struct LightTerms {
  dvec3 ambient{0.0};
  dvec3 diffuse{0.0};
  dvec3 specular{0.0};
};

LightTerms shade_light(const Light& light, SpecularModel model, const Material& m, const dvec3& v,
                       const dvec3& n, const dvec3& e) {
  dvec3 L(0.0);
  double att = 1.0;
  double spot = 1.0;
  if (light.type == LightType::Directional) {
    L = -normalize_or_zero(to_dvec3(light.direction));
  } else {
    const dvec3 w = to_dvec3(light.position) - v;
    const double dist = glm::length(w);
    if (dist != 0.0) L = w / dist;
    const double kc = light.attenuation[0];
    const double kl = light.attenuation[1];
    const double kq = light.attenuation[2];
    att = 1.0 / std::max(kc + kl * dist + kq * dist * dist, kFltMin) *
          range_window(dist, light.range);

    if (light.type == LightType::Spot && light.cutoff != 180.0f) {
      const double cs = std::min(-glm::dot(L, normalize_or_zero(to_dvec3(light.direction))), 1.0);
      // sin of the complement rather than cos: exactly 0 at 90 degrees and exactly 1 at 0.
      const double cos_cutoff =
          std::sin((90.0 - static_cast<double>(light.cutoff)) * glm::pi<double>() / 180.0);
      spot = cs <= cos_cutoff ? 0.0 : std::pow(cs, static_cast<double>(light.exponent));
    }
  }

  const dvec3 ka = to_dvec3(m.ambient);
  const dvec3 kd = to_dvec3(m.diffuse);
  const dvec3 ks = to_dvec3(m.specular);
  const dvec3 ci = to_dvec3(light.color);
  const dvec3 ai = to_dvec3(light.ambient);

  LightTerms t;
  t.ambient = att * spot * ka * ai;

  const double ndotl = glm::dot(n, L);
  if (ndotl <= 0.0) return t;  // facing away (or no defined direction): no diffuse, no specular

  double x = 0.0;
  if (model == SpecularModel::Phong) {
    const dvec3 R = 2.0 * ndotl * n - L;
    x = glm::clamp(glm::dot(R, e), 0.0, 1.0);
  } else {
    const dvec3 h = normalize_or_zero(L + e);
    x = glm::clamp(glm::dot(n, h), 0.0, 1.0);
  }
  // std::pow(0, 0) is 1, so shininess 0 gives S = 1 wherever the light reaches.
  const double S = std::pow(x, static_cast<double>(m.shininess));

  t.diffuse = att * spot * ndotl * kd * ci;
  t.specular = att * spot * S * ks * ci;
  return t;
}

}  // namespace

ReferenceSample shade_reference_sample(const Scene& scene, const DVec3& position,
                                       const DVec3& normal, std::size_t material_index) {
  if (material_index >= scene.materials().size()) {
    throw InputError("material index " + std::to_string(material_index) +
                     " is out of range: the scene has " + std::to_string(scene.materials().size()) +
                     " material(s)");
  }
  const Material& m = scene.materials()[material_index];
  const dvec3 v = to_dvec3(position);
  const dvec3 n = normalize_or_zero(to_dvec3(normal));
  const dvec3 e = normalize_or_zero(to_dvec3(scene.eye()) - v);

  dvec3 ambient = to_dvec3(m.emission) + to_dvec3(m.ambient) * to_dvec3(scene.ambient());
  dvec3 diffuse(0.0);
  dvec3 specular(0.0);
  for (const Light& light : scene.lights()) {
    const LightTerms t = shade_light(light, scene.specular_model(), m, v, n, e);
    ambient += t.ambient;
    diffuse += t.diffuse;
    specular += t.specular;
  }

  dvec3 rgb = ambient + diffuse + specular;
  if (scene.clamp()) rgb = glm::clamp(rgb, 0.0, 1.0);

  ReferenceSample out;
  out.ambient = to_array(ambient);
  out.diffuse = to_array(diffuse);
  out.specular = to_array(specular);
  out.rgb = to_array(rgb);
  return out;
}

void shade_reference(const Scene& scene, const Samples& samples, double* rgb, double* ambient,
                     double* diffuse, double* specular) {
  const std::size_t count = samples.size();
  if (rgb == nullptr) throw InputError("shade_reference: the rgb output is required");
  if (samples.normals.count != count) {
    throw InputError("sample arrays have mismatched lengths: " + std::to_string(count) +
                     " positions, " + std::to_string(samples.normals.count) + " normals");
  }
  if (samples.has_materials() && samples.material_count != count) {
    throw InputError("sample arrays have mismatched lengths: " + std::to_string(count) +
                     " positions, " + std::to_string(samples.material_count) + " material indices");
  }
  if (samples.mask != nullptr && samples.mask_count != count) {
    throw InputError("sample arrays have mismatched lengths: " + std::to_string(count) +
                     " positions, " + std::to_string(samples.mask_count) + " mask values");
  }
  check_vec3_input(samples.positions, "positions");
  check_vec3_input(samples.normals, "normals");
  // Checked up front so that a bad index leaves the outputs untouched. Masked-out samples are
  // never shaded, so their index is not looked at.
  const std::size_t material_total = scene.materials().size();
  for (std::size_t i = 0; i < count; ++i) {
    if (samples.masked_out(i)) continue;
    const std::uint32_t mi = samples.material(i);
    if (mi >= material_total) {
      throw InputError("sample " + std::to_string(i) + ": material index " + std::to_string(mi) +
                       " is out of range: the scene has " + std::to_string(material_total) +
                       " material(s)");
    }
  }

  auto store = [](double* dst, std::size_t i, const DVec3& value) {
    if (dst == nullptr) return;
    for (int c = 0; c < 3; ++c) dst[3 * i + c] = value[c];
  };
  for (std::size_t i = 0; i < count; ++i) {
    ReferenceSample s;  // all zero: what masked-out samples get
    if (!samples.masked_out(i)) {
      float p[3];
      float nrm[3];
      samples.positions.get(i, p);
      samples.normals.get(i, nrm);
      s = shade_reference_sample(scene, DVec3{p[0], p[1], p[2]}, DVec3{nrm[0], nrm[1], nrm[2]},
                                 samples.material(i));
    }
    store(rgb, i, s.rgb);
    store(ambient, i, s.ambient);
    store(diffuse, i, s.diffuse);
    store(specular, i, s.specular);
  }
}

}  // namespace clshade
