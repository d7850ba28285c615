#include "features.hpp"

#include <algorithm>
#include <array>
#include <sstream>

namespace clshade {

namespace {

// Must match CLSHADE_ATT_* and CLSHADE_SPEC_* / CLSHADE_POW_* in kernels/shade.cl.
enum AttForm { kAttGeneral = 0, kAttNone = 1, kAttConstant = 2, kAttLinear = 3, kAttQuadratic = 4 };
constexpr const char* kAttNames[] = {"CLSHADE_ATT_GENERAL", "CLSHADE_ATT_NONE",
                                     "CLSHADE_ATT_CONSTANT", "CLSHADE_ATT_LINEAR",
                                     "CLSHADE_ATT_QUADRATIC"};

AttForm attenuation_form(const Vec3& k) {
  if (k[1] == 0 && k[2] == 0) return k[0] == 1 ? kAttNone : kAttConstant;
  if (k[2] == 0) return kAttLinear;
  if (k[0] == 0 && k[1] == 0) return kAttQuadratic;
  return kAttGeneral;
}

// Light groups in packing order: directional; then lights without a cone (point lights and
// spots with cutoff 180), first without a range, then with one, by attenuation form; then spots
// with a cone in the same order.
struct Group {
  int order;
  bool directional;
  AttForm form;
  bool cone;
  bool ranged;
};

Group group_of(const Light& l) {
  if (l.type == LightType::Directional) return {0, true, kAttNone, false, false};
  const bool cone = l.type == LightType::Spot && l.cutoff != 180.0f;
  const bool ranged = l.range > 0.0f;
  const AttForm form = attenuation_form(l.attenuation);
  return {1 + (cone ? 10 : 0) + (ranged ? 5 : 0) + static_cast<int>(form), false, form, cone,
          ranged};
}

bool integer_exponent(float p) {
  return p <= 256.0f && p == static_cast<float>(static_cast<int>(p));
}

}  // namespace

SceneFeatures scene_features(const Scene& scene, bool specialise) {
  SceneFeatures f;
  const auto& lights = scene.lights();
  f.light_order.resize(lights.size());
  for (std::size_t i = 0; i < lights.size(); ++i) f.light_order[i] = i;
  f.group_starts = {0, lights.size()};
  if (!specialise) return f;

  std::stable_sort(f.light_order.begin(), f.light_order.end(), [&](std::size_t a, std::size_t b) {
    return group_of(lights[a]).order < group_of(lights[b]).order;
  });
  bool specular = false, integer = true;
  for (const Material& m : scene.materials()) {
    if (m.specular[0] > 0 || m.specular[1] > 0 || m.specular[2] > 0) {
      specular = true;
      integer = integer && integer_exponent(m.shininess);
    }
  }
  std::ostringstream os;
  os << " -DCLSHADE_SPECIALISED -DCLSHADE_SPEC="
     << (!specular                                        ? "CLSHADE_SPEC_NONE"
         : scene.specular_model() == SpecularModel::Blinn ? "CLSHADE_SPEC_BLINN"
                                                          : "CLSHADE_SPEC_PHONG")
     << " -DCLSHADE_POW=" << (integer ? "CLSHADE_POW_INTEGER" : "CLSHADE_POW_ANY");
  // X(group, count, offset, kind, form, cone, ranged) for each non-empty group; no spaces (the
  // options string is split on them).
  std::ostringstream groups;
  f.group_starts = {0};
  std::size_t i = 0;
  while (i < f.light_order.size()) {
    const Group g = group_of(lights[f.light_order[i]]);
    std::size_t j = i;
    while (j < f.light_order.size() && group_of(lights[f.light_order[j]]).order == g.order) ++j;
    groups << "X(" << (f.group_starts.size() - 1) << "u," << (j - i) << "u," << i << "u,"
           << (g.directional ? "CLSHADE_LIGHT_DIRECTIONAL" : "CLSHADE_LIGHT_POINT") << ","
           << kAttNames[g.form] << "," << (g.cone ? 1 : 0) << "," << (g.ranged ? 1 : 0) << ")";
    f.group_starts.push_back(j);
    i = j;
  }
  if (f.group_starts.size() == 1) f.group_starts.push_back(0);  // no lights: one empty group
  os << " -DCLSHADE_GROUP_COUNT=" << (f.group_starts.size() - 1) << "u";
  os << " -DCLSHADE_LIGHT_GROUPS(X)=" << groups.str();
  f.defines = os.str();
  return f;
}

}  // namespace clshade
