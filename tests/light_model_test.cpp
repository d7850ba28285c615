// What each light is and the order lights take on the device (host/lib/light_model.cpp).
#include "light_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

Scene base_scene() {
  std::mt19937 rng(51);
  return test::random_scene(rng, {1, 3, 2, SpecularModel::Phong, false, 2});
}

TEST(LightModel, LightsArePackedGroupByGroupInAStableOrder) {
  const SceneDesc d = base_scene().desc();
  const LightModel m = derive_lights(Scene(d));
  ASSERT_EQ(m.lights.size(), d.lights.size());
  // Every light exactly once.
  std::vector<bool> seen(d.lights.size());
  for (const DerivedLight& l : m.lights) seen.at(l.scene_index) = true;
  for (bool s : seen) EXPECT_TRUE(s);
  // Directional lights first; within a group, scene order.
  EXPECT_EQ(d.lights[m.lights[0].scene_index].type, LightType::Directional);
  for (const LightGroup& g : m.groups)
    for (std::size_t k = g.begin + 1; k < g.end; ++k)
      EXPECT_LT(m.lights[k - 1].scene_index, m.lights[k].scene_index);
}

// Ranged and unranged lights of the same kind and attenuation form are separate groups (the
// window is compiled in only where a light has a range), and the groups delimit the lights in
// packing order: each group's lights share kind, cone, range and form.
TEST(LightModel, LightsWithARangeFormTheirOwnGroups) {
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
  const LightModel m = derive_lights(Scene(d));
  ASSERT_EQ(m.groups.size(), 4u);
  const std::vector<std::size_t> starts = m.group_starts();
  ASSERT_EQ(starts.size(), 5u);
  EXPECT_EQ(starts.front(), 0u);
  EXPECT_EQ(starts.back(), d.lights.size());
  for (const LightGroup& g : m.groups) {
    ASSERT_LT(g.begin, g.end) << "groups are never empty";
    EXPECT_EQ(g.form, AttForm::Quadratic);
    for (std::size_t k = g.begin; k < g.end; ++k) {
      const Light& l = d.lights[m.lights[k].scene_index];
      EXPECT_EQ(l.type == LightType::Spot, g.cone);
      EXPECT_EQ(l.range > 0.0f, g.ranged);
    }
  }
  EXPECT_TRUE(m.any_range);
  EXPECT_TRUE(m.any_positional);
}

TEST(LightModel, ASpotWithCutoff180HasNoConeAndGroupsWithPointLights) {
  SceneDesc d = base_scene().desc();
  d.lights.clear();
  Light point;
  point.type = LightType::Point;
  Light spot = point;
  spot.type = LightType::Spot;
  spot.cutoff = 180.0f;
  spot.exponent = 7.5f;
  d.lights = {point, spot};
  const LightModel m = derive_lights(Scene(d));
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_FALSE(m.groups[0].cone);
  EXPECT_FALSE(has_cone(spot));
  spot.cutoff = 90.0f;
  EXPECT_TRUE(has_cone(spot));
}

TEST(LightModel, AttenuationFormsLeaveOutTheZeroTerms) {
  EXPECT_EQ(attenuation_form({1, 0, 0}), AttForm::None);
  EXPECT_EQ(attenuation_form({2, 0, 0}), AttForm::Constant);
  EXPECT_EQ(attenuation_form({0, 0, 0}), AttForm::Constant);
  EXPECT_EQ(attenuation_form({0.5f, 0.3f, 0}), AttForm::Linear);
  EXPECT_EQ(attenuation_form({0, 0, 1}), AttForm::Quadratic);
  EXPECT_EQ(attenuation_form({1, 0, 1}), AttForm::General);
  EXPECT_EQ(attenuation_form({0, 1, 1}), AttForm::General);
}

TEST(LightModel, ConeCosinesAreExactAtZeroAndNinetyDegrees) {
  EXPECT_EQ(cos_degrees(0.0), 1.0);
  EXPECT_EQ(cos_degrees(90.0), 0.0);
}

}  // namespace
}  // namespace clshade
