#include "light_model.hpp"

#include <algorithm>
#include <cmath>

namespace clshade {

AttForm attenuation_form(const Vec3& k) {
  if (k[1] == 0 && k[2] == 0) return k[0] == 1 ? AttForm::None : AttForm::Constant;
  if (k[2] == 0) return AttForm::Linear;
  if (k[0] == 0 && k[1] == 0) return AttForm::Quadratic;
  return AttForm::General;
}

double cos_degrees(double degrees) { return std::sin((90.0 - degrees) * M_PI / 180.0); }

namespace {

// The group's place in packing order (see LightModel::lights).
int group_rank(const DerivedLight& l) {
  if (l.directional) return 0;
  return 1 + (l.cone ? 10 : 0) + (l.ranged ? 5 : 0) + static_cast<int>(l.form);
}

DerivedLight derive(const Light& l, std::size_t index) {
  DerivedLight d;
  d.scene_index = index;
  d.directional = l.type == LightType::Directional;
  d.cone = has_cone(l);
  d.ranged = has_range(l);
  d.ambient = l.ambient[0] > 0 || l.ambient[1] > 0 || l.ambient[2] > 0;
  d.form = d.directional ? AttForm::None : attenuation_form(l.attenuation);
  if (d.directional || l.type == LightType::Spot) {
    const double x = l.direction[0], y = l.direction[1], z = l.direction[2];
    const double len = std::sqrt(x * x + y * y + z * z);
    const double sign = d.directional ? -1.0 : 1.0;  // towards the light
    d.direction = {sign * x / len, sign * y / len, sign * z / len};
  }
  if (d.cone) d.cos_cutoff = cos_degrees(l.cutoff);
  if (d.ranged) d.inv_range2 = 1.0 / (static_cast<double>(l.range) * l.range);
  return d;
}

}  // namespace

std::vector<std::size_t> LightModel::group_starts() const {
  std::vector<std::size_t> starts;
  for (const LightGroup& g : groups) starts.push_back(g.begin);
  starts.push_back(lights.size());
  return starts;
}

LightModel derive_lights(const Scene& scene) {
  LightModel m;
  const std::vector<Light>& lights = scene.lights();
  m.lights.reserve(lights.size());
  for (std::size_t i = 0; i < lights.size(); ++i) m.lights.push_back(derive(lights[i], i));
  std::stable_sort(
      m.lights.begin(), m.lights.end(),
      [](const DerivedLight& a, const DerivedLight& b) { return group_rank(a) < group_rank(b); });
  for (std::size_t i = 0; i < m.lights.size();) {
    const DerivedLight& first = m.lights[i];
    std::size_t j = i;
    while (j < m.lights.size() && group_rank(m.lights[j]) == group_rank(first)) ++j;
    m.groups.push_back(LightGroup{first.directional, first.form, first.cone, first.ranged, i, j});
    i = j;
  }
  for (const DerivedLight& l : m.lights) {
    m.any_ambient = m.any_ambient || l.ambient;
    m.any_positional = m.any_positional || !l.directional;
    m.any_range = m.any_range || l.ranged;
  }
  return m;
}

}  // namespace clshade
