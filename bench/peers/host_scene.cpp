#include "host_scene.hpp"

#include <cmath>

namespace clshade::bench {

HostScene make_host_scene(const Scene& scene) {
  HostScene h{};
  for (int c = 0; c < 3; ++c) {
    h.eye[c] = scene.eye()[c];
    h.global_ambient[c] = scene.ambient()[c];
  }
  h.blinn = scene.specular_model() == SpecularModel::Blinn;
  const Material& m = scene.materials().at(0);
  for (int c = 0; c < 3; ++c) {
    h.ka[c] = m.ambient[c];
    h.kd[c] = m.diffuse[c];
    h.ks[c] = m.specular[c];
    h.ke[c] = m.emission[c];
  }
  h.shininess = m.shininess;
  for (const Light& l : scene.lights()) {
    HostLight p{};
    p.type = l.type;
    const double dx = l.direction[0], dy = l.direction[1], dz = l.direction[2];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double sign = l.type == LightType::Directional ? -1.0 : 1.0;
    p.dir[0] = static_cast<float>(sign * dx / len);
    p.dir[1] = static_cast<float>(sign * dy / len);
    p.dir[2] = static_cast<float>(sign * dz / len);
    for (int c = 0; c < 3; ++c) {
      p.pos[c] = l.position[c];
      p.color[c] = l.color[c];
      p.ambient[c] = l.ambient[c];
    }
    p.att_c = l.attenuation[0];
    p.att_l = l.attenuation[1];
    p.att_q = l.attenuation[2];
    p.has_cone = l.type == LightType::Spot && l.cutoff != 180.0f;
    p.cos_cutoff = static_cast<float>(std::sin((90.0 - l.cutoff) * M_PI / 180.0));
    p.exponent = l.exponent;
    h.lights.push_back(p);
  }
  return h;
}

}  // namespace clshade::bench
