// The kernel configuration a scene gets (host/lib/plan.cpp): its build options are the
// program's identity, so they must change exactly when the compiled kernel would differ.
#include "plan.hpp"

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

std::string options_of(const Scene& scene, bool specialise = true,
                       Precision precision = Precision::Precise) {
  ShadeOptions o;
  o.specialise = specialise ? Specialise::Always : Specialise::Never;
  o.precision = precision;
  return kernel_config(test::context().device(), o, scene, derive_lights(scene)).build_options();
}

// The plan the test device gets for `scene` (base_scene() by default) under `o`.
Plan plan_of(const ShadeOptions& o, const Scene& scene = base_scene()) {
  return make_plan(test::context().device(), o, scene, derive_lights(scene));
}

TEST(Plan, SameSceneGivesTheSameOptionsString) {
  EXPECT_EQ(options_of(base_scene()), options_of(base_scene()));
}

TEST(Plan, MovingOrRecolouringLightsKeepsTheOptions) {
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
  EXPECT_EQ(options_of(a), options_of(b));
}

// Light counts are run-time values: a scene that gains or loses a light of a kind it already
// has needs no new program.
TEST(Plan, AddingOrRemovingALightOfAKindAlreadyPresentKeepsTheOptions) {
  SceneDesc d = base_scene().desc();
  const std::string base = options_of(Scene(d));
  d.lights.push_back(d.lights[1]);
  d.lights.push_back(d.lights[1]);
  EXPECT_EQ(base, options_of(Scene(d)));
}

TEST(Plan, ChangingTheFeatureSetChangesTheOptions) {
  const std::string base = options_of(base_scene());
  auto changed = [&](auto edit) {
    SceneDesc d = base_scene().desc();
    edit(d);
    return options_of(Scene(d));
  };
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
              for (auto& m : d.materials) m.shininess = std::round(m.shininess);  // integers
            }));
  EXPECT_NE(base, changed([](SceneDesc& d) {
              for (auto& l : d.lights) l.ambient = {0, 0, 0};  // no light has an ambient colour
            }));
}

TEST(Plan, OneIntegerShininessIsCompiledInAndOthersAreNot) {
  SceneDesc d = base_scene().desc();
  for (auto& m : d.materials) m.shininess = 32;
  const std::string uniform = options_of(Scene(d));
  EXPECT_NE(uniform.find("-DCLSHADE_POW=CLSHADE_POW_UNIFORM -DCLSHADE_SHININESS=32u"),
            std::string::npos)
      << uniform;
  d.materials[1].shininess = 16;
  const std::string integer = options_of(Scene(d));
  EXPECT_NE(integer.find("-DCLSHADE_POW=CLSHADE_POW_INTEGER"), std::string::npos) << integer;
  EXPECT_EQ(integer.find("CLSHADE_SHININESS"), std::string::npos) << integer;
  // A material without a specular colour does not count.
  d.materials[1].specular = {0, 0, 0};
  EXPECT_EQ(options_of(Scene(d)), uniform);
}

// One shared non-integer shininess that the mode fits (host/lib/power_fit.hpp): its integer
// part is squared in straight-line code and only its fit's terms are evaluated. At 31.5 precise
// needs a quartic (a cubic is 5.1e-5 off, over its 1e-5) and fast's cubic is within its 2^-12;
// 10.5 is fitted by neither, and the reference precision fits nothing.
TEST(Plan, OneFittedShininessCompilesItsIntegerPartAndItsFitsDegree) {
  SceneDesc d = base_scene().desc();
  for (auto& m : d.materials) m.shininess = 31.5f;
  const std::string precise = options_of(Scene(d), true, Precision::Precise);
  EXPECT_NE(precise.find("-DCLSHADE_SPLIT_N=31u -DCLSHADE_SPLIT_DEGREE=4 "), std::string::npos)
      << precise;
  const std::string fast = options_of(Scene(d), true, Precision::Fast);
  EXPECT_NE(fast.find("-DCLSHADE_SPLIT_N=31u -DCLSHADE_SPLIT_DEGREE=3 "), std::string::npos)
      << fast;
  EXPECT_EQ(options_of(Scene(d), true, Precision::Reference).find("SPLIT"), std::string::npos);
  for (auto& m : d.materials) m.shininess = 10.5f;
  for (Precision p : {Precision::Precise, Precision::Fast})
    EXPECT_EQ(options_of(Scene(d), true, p).find("SPLIT"), std::string::npos) << to_string(p);
}

TEST(Plan, MatteSceneWithOneSunHasNoSpecularAndOneGroup) {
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
  const std::string options = options_of(Scene(d));
  EXPECT_NE(options.find("CLSHADE_SPEC=CLSHADE_SPEC_NONE"), std::string::npos) << options;
  EXPECT_NE(options.find("-DCLSHADE_GROUP_COUNT=1u"), std::string::npos) << options;
  EXPECT_NE(options.find("X(0u,CLSHADE_LIGHT_DIRECTIONAL,"), std::string::npos) << options;
  EXPECT_EQ(options.find("CLSHADE_LIGHT_POSITIONAL"), std::string::npos) << options;
}

// Without lights there is no light loop to specialise, and the generic kernel skips the samples'
// geometry as the specialised one does (kernels/samples.cl): WhenReady builds nothing for such a
// scene (a build that could never pay), Always still does what it is asked.
TEST(Plan, WhenReadySpecialisesNoSceneWithoutLights) {
  SceneDesc d = base_scene().desc();
  d.lights.clear();
  const Scene dark(d);
  ShadeOptions o;
  ASSERT_EQ(o.specialise, Specialise::WhenReady);
  EXPECT_FALSE(plan_of(o, dark).config.specialised);
  EXPECT_TRUE(plan_of(o).config.specialised);
  EXPECT_NE(options_of(dark).find("-DCLSHADE_SPECIALISED"), std::string::npos);  // Always
}

TEST(Plan, TheGenericKernelHasNoSceneOptions) {
  const std::string generic = options_of(base_scene(), false);
  EXPECT_EQ(generic.find("CLSHADE_SPECIALISED"), std::string::npos) << generic;
  SceneDesc d = base_scene().desc();
  d.specular_model = SpecularModel::Blinn;
  d.lights.resize(1);
  EXPECT_EQ(options_of(Scene(d), false), generic);
}

// 32 samples per work-item are two blocks of OpenCL C's widest vector, float16.
TEST(Plan, AWidthOf32IsTwoBlocksOf16) {
  ShadeOptions o;
  o.shape = KernelShape::Vector;
  o.vector_width = 32;
  const Plan plan = plan_of(o);
  EXPECT_EQ(plan.config.lanes, 32u);
  const std::string options = plan.options(KernelRole::Plain);
  EXPECT_NE(options.find("-DCLSHADE_LANES=16 "), std::string::npos) << options;
  EXPECT_NE(options.find("-DCLSHADE_BLOCKS=2"), std::string::npos) << options;
  o.vector_width = 16;
  const std::string one = plan_of(o).options(KernelRole::Plain);
  EXPECT_EQ(one.find("CLSHADE_BLOCKS"), std::string::npos) << one;
}

// A work-item's samples share one tile's light lists: the chosen width never exceeds the tile,
// and a given one that does is an error.
TEST(Plan, TheWorkItemFitsInACullTile) {
  ShadeOptions o;
  o.shape = KernelShape::Vector;
  o.cull_threshold = 0.01;
  o.cull_tile_size = 16;
  EXPECT_LE(plan_of(o).config.lanes, 16u);
  o.vector_width = 32;
  EXPECT_THROW(plan_of(o), InputError);
  o.cull_tile_size = 32;
  EXPECT_EQ(plan_of(o).config.lanes, 32u);
}

TEST(Plan, BadWidthsAndPrecisionCombinationsAreRejected) {
  ShadeOptions o;
  o.vector_width = 3;
  EXPECT_THROW(plan_of(o), InputError);
  o.vector_width = 0;
  o.precision = Precision::Reference;
  o.half_storage = true;
  EXPECT_THROW(plan_of(o), InputError);
}

}  // namespace
}  // namespace clshade
