// Scene features -> build options, and the specialised kernels against the generic one.
#include "features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

Scene base_scene() {
  std::mt19937 rng(51);
  return test::random_scene(rng, {1, 3, 2, SpecularModel::Phong, false, 2});
}

TEST(Features, SameSceneGivesTheSameOptionsString) {
  EXPECT_EQ(scene_features(base_scene(), true).defines, scene_features(base_scene(), true).defines);
}

TEST(Features, MovingOrRecolouringLightsKeepsTheOptions) {
  Scene a = base_scene();
  Light l = a.lights()[2];
  l.attenuation = {1, 0.1f, 0.01f};
  a.set_light(2, l);
  Scene b = a;
  l.position = {7, -3, 2};
  l.color = {0.1f, 9, 3};
  l.ambient = {0.2f, 0.2f, 0.2f};
  l.attenuation = {2, 0.3f, 0.05f};  // other values, the same form
  b.set_light(2, l);
  b.set_eye({1, 2, 3});
  EXPECT_EQ(scene_features(a, true).defines, scene_features(b, true).defines);
}

TEST(Features, ChangingTheFeatureSetChangesTheOptions) {
  const std::string base = scene_features(base_scene(), true).defines;
  auto changed = [&](auto edit) {
    SceneDesc d = base_scene().desc();
    edit(d);
    return scene_features(Scene(d), true).defines;
  };
  EXPECT_NE(base, changed([](SceneDesc& d) { d.lights.push_back(d.lights[1]); }));  // a count
  EXPECT_NE(base, changed([](SceneDesc& d) { d.specular_model = SpecularModel::Blinn; }));
  EXPECT_NE(base, changed([](SceneDesc& d) {
              for (auto& m : d.materials) m.specular = {0, 0, 0};  // matte: no powers at all
            }));
  EXPECT_NE(base, changed([](SceneDesc& d) {
              for (auto& l : d.lights) l.attenuation = {0, 0, 2};  // every light quadratic
            }));
  EXPECT_NE(base, changed([](SceneDesc& d) {
              for (auto& l : d.lights) l.cutoff = 180;  // no cones
            }));
  EXPECT_NE(base, changed([](SceneDesc& d) {
              for (auto& m : d.materials)
                m.shininess = std::round(m.shininess);  // integer shininess
            }));
}

TEST(Features, MatteSceneWithOneSunHasNoSpecularAndOneGroup) {
  SceneDesc d;
  Material m;
  m.name = "matte";
  m.diffuse = {0.5f, 0.5f, 0.5f};
  m.shininess = 17.3f;  // irrelevant without a specular colour
  d.materials = {m};
  Light sun;
  sun.type = LightType::Directional;
  sun.direction = {0, -1, 0};
  d.lights = {sun};
  const std::string defines = scene_features(Scene(d), true).defines;
  EXPECT_NE(defines.find("CLSHADE_SPEC=CLSHADE_SPEC_NONE"), std::string::npos) << defines;
  EXPECT_NE(defines.find("X(0u,1u,0u,CLSHADE_LIGHT_DIRECTIONAL"), std::string::npos) << defines;
  EXPECT_EQ(defines.find("CLSHADE_LIGHT_POINT"), std::string::npos) << defines;
}

TEST(Features, LightsArePackedGroupByGroupInAStableOrder) {
  SceneDesc d = base_scene().desc();
  SceneFeatures f = scene_features(Scene(d), true);
  ASSERT_EQ(f.light_order.size(), d.lights.size());
  // Every light exactly once.
  std::vector<bool> seen(d.lights.size());
  for (std::size_t i : f.light_order) seen.at(i) = true;
  for (bool s : seen) EXPECT_TRUE(s);
  // Directional lights first.
  EXPECT_EQ(d.lights[f.light_order[0]].type, LightType::Directional);
  // The generic kernel keeps the scene's order and has no scene defines.
  SceneFeatures g = scene_features(Scene(d), false);
  EXPECT_TRUE(g.defines.empty());
  for (std::size_t i = 0; i < g.light_order.size(); ++i) EXPECT_EQ(g.light_order[i], i);
}

// Ranged and unranged lights of the same kind and attenuation form are separate groups (the
// window is compiled in only where a light has a range), and group_starts delimits the groups
// in packing order: each group's lights share kind, cone and range.
TEST(Features, LightsWithARangeFormTheirOwnGroups) {
  SceneDesc d = base_scene().desc();
  d.lights.clear();
  for (int i = 0; i < 6; ++i) {
    Light l;
    l.type = i < 3 ? LightType::Point : LightType::Spot;
    l.cutoff = 40.0f;
    l.attenuation = {0.0f, 0.0f, 1.0f};
    l.range = (i % 3 == 1) ? 0.0f : 2.0f + i;
    d.lights.push_back(l);
  }
  const SceneFeatures f = scene_features(Scene(d), true);
  EXPECT_NE(f.defines.find("CLSHADE_ATT_QUADRATIC,0,1)"), std::string::npos) << f.defines;
  EXPECT_NE(f.defines.find("CLSHADE_ATT_QUADRATIC,0,0)"), std::string::npos) << f.defines;
  EXPECT_NE(f.defines.find("CLSHADE_ATT_QUADRATIC,1,1)"), std::string::npos) << f.defines;
  EXPECT_NE(f.defines.find("CLSHADE_ATT_QUADRATIC,1,0)"), std::string::npos) << f.defines;
  EXPECT_NE(f.defines.find("-DCLSHADE_GROUP_COUNT=4u"), std::string::npos) << f.defines;
  ASSERT_EQ(f.group_starts.size(), 5u);
  EXPECT_EQ(f.group_starts.front(), 0u);
  EXPECT_EQ(f.group_starts.back(), d.lights.size());
  for (std::size_t g = 0; g + 1 < f.group_starts.size(); ++g) {
    ASSERT_LT(f.group_starts[g], f.group_starts[g + 1]) << "groups are never empty";
    const Light& first = d.lights[f.light_order[f.group_starts[g]]];
    for (std::size_t k = f.group_starts[g]; k < f.group_starts[g + 1]; ++k) {
      const Light& l = d.lights[f.light_order[k]];
      EXPECT_EQ(l.type, first.type);
      EXPECT_EQ(l.range > 0.0f, first.range > 0.0f);
    }
  }
  // The generic kernel: one group of every light.
  const SceneFeatures g = scene_features(Scene(d), false);
  EXPECT_EQ(g.group_starts, (std::vector<std::size_t>{0, d.lights.size()}));
}

// Random scenes across the feature combinations: each light kind alone and mixed, every
// attenuation form, the three specular cases, integer and non-integer shininess, one material
// or a table. Specialised and generic each stay within the precise bound of the double
// reference, so they agree within twice that bound.
TEST(Features, SpecialisedAndGenericKernelsAgreeOnEveryFeatureCombination) {
  Shader shader(test::context());
  std::mt19937 rng(52);
  const Vec3 forms[] = {{1, 0, 0}, {2, 0, 0}, {0.5f, 0.3f, 0}, {0, 0, 1}, {1, 0.1f, 0.01f}};
  for (int combo = 0; combo < 20; ++combo) {
    const int kinds = combo % 7 + 1;  // bit 0 directional, bit 1 point, bit 2 spot
    test::SceneRecipe r;
    r.directional = (kinds & 1) ? 2 : 0;
    r.point = (kinds & 2) ? 3 : 0;
    r.spot = (kinds & 4) ? 3 : 0;
    r.model = (combo % 2) ? SpecularModel::Blinn : SpecularModel::Phong;
    r.materials = (combo % 3 == 0) ? 1 : 4;
    SceneDesc d = test::random_scene(rng, r).desc();
    for (std::size_t i = 0; i < d.lights.size(); ++i)
      d.lights[i].attenuation = forms[(combo + i) % 5];
    const bool integer = combo % 4 < 2;
    const bool matte = combo % 5 == 4;
    for (auto& m : d.materials) {
      if (integer) m.shininess = std::round(m.shininess);
      if (matte) m.specular = {0, 0, 0};
    }
    Scene scene(d);
    SampleBuffer s = test::random_samples(rng, 517, r.materials > 1 ? r.materials : 0);
    const std::size_t n = s.size();
    std::vector<double> ref(3 * n);
    shade_reference(scene, s.view(), ref.data());
    double p = 0;
    for (const auto& m : d.materials) p = std::max<double>(p, m.shininess);
    for (const auto& l : d.lights) p = std::max<double>(p, l.exponent);
    std::vector<float> spec(3 * n), gen(3 * n);
    Outputs out;
    out.size = n;
    ShadeOptions o;
    out.rgb = spec.data();
    shader.shade(scene, s.view(), out, o);
    o.specialise = false;
    out.rgb = gen.data();
    shader.shade(scene, s.view(), out, o);
    std::size_t failures = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (test::discontinuity_margin(scene, s, i) < 1e-5) continue;  // see shader_test.cpp
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * i + c;
        const double bound =
            64.0 * std::ldexp(1.0, -23) * (1.0 + p) * std::abs(ref[k]) + std::ldexp(1.0, -24);
        if ((std::abs(spec[k] - ref[k]) > bound || std::abs(gen[k] - ref[k]) > bound ||
             std::abs(spec[k] - gen[k]) > 2 * bound) &&
            failures++ < 5) {
          ADD_FAILURE() << "combination " << combo << " sample " << i << " channel " << c
                        << ": specialised " << spec[k] << ", generic " << gen[k] << ", reference "
                        << ref[k] << ", bound " << bound << "\n"
                        << scene_features(scene, true).defines;
        }
      }
    }
    EXPECT_EQ(failures, 0u) << "combination " << combo;
  }
}

}  // namespace
}  // namespace clshade
