// Scene validation through the C++ API: the Scene constructor, validate_scene, set_light, set_eye.
#include "clshade/scene.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "clshade/errors.hpp"

namespace clshade {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Passes when f throws InputError and the message starts with `prefix` and contains every part.
template <class F>
::testing::AssertionResult ThrowsInputError(F&& f, const std::string& prefix,
                                            const std::vector<std::string>& parts) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind(prefix, 0) != 0) {
      return ::testing::AssertionFailure()
             << "message \"" << msg << "\" does not start with \"" << prefix << "\"";
    }
    for (const auto& part : parts) {
      if (msg.find(part) == std::string::npos) {
        return ::testing::AssertionFailure()
               << "message \"" << msg << "\" does not contain \"" << part << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

Light directional() {
  Light l;
  l.type = LightType::Directional;
  l.direction = {0.0f, -1.0f, -1.0f};
  return l;
}

Light point() {
  Light l;
  l.type = LightType::Point;
  l.position = {2.0f, 3.0f, 1.0f};
  l.color = {10.0f, 9.0f, 8.0f};
  return l;
}

Light spot() {
  Light l;
  l.type = LightType::Spot;
  l.position = {0.0f, 4.0f, 0.0f};
  l.direction = {0.0f, -1.0f, 0.0f};
  l.color = {20.0f, 20.0f, 20.0f};
  l.attenuation = {1.0f, 0.1f, 0.01f};
  l.cutoff = 30.0f;
  l.exponent = 8.0f;
  return l;
}

// lights[0] directional, lights[1] point, lights[2] spot.
SceneDesc valid_desc() {
  SceneDesc d;
  d.eye = {0.0f, 1.0f, 5.0f};
  d.ambient = {0.05f, 0.05f, 0.05f};
  Material m;
  m.name = "plastic";
  m.ambient = {0.1f, 0.1f, 0.1f};
  m.diffuse = {0.7f, 0.2f, 0.2f};
  m.specular = {0.5f, 0.5f, 0.5f};
  m.shininess = 32.0f;
  d.materials.push_back(m);
  d.lights = {directional(), point(), spot()};
  return d;
}

TEST(SceneConstructor, KeepsAValidScene) {
  SceneDesc d = valid_desc();
  d.specular_model = SpecularModel::Blinn;
  d.clamp = true;
  Scene s(d);
  EXPECT_EQ(s.eye(), (Vec3{0.0f, 1.0f, 5.0f}));
  EXPECT_EQ(s.ambient(), (Vec3{0.05f, 0.05f, 0.05f}));
  EXPECT_EQ(s.specular_model(), SpecularModel::Blinn);
  EXPECT_TRUE(s.clamp());
  ASSERT_EQ(s.materials().size(), 1u);
  EXPECT_EQ(s.materials()[0].name, "plastic");
  EXPECT_EQ(s.materials()[0].shininess, 32.0f);
  ASSERT_EQ(s.lights().size(), 3u);
  EXPECT_EQ(s.lights()[2].type, LightType::Spot);
  EXPECT_EQ(s.lights()[2].cutoff, 30.0f);
  EXPECT_EQ(&s.desc().lights, &s.lights());
}

TEST(SceneConstructor, AcceptsNoLights) {
  SceneDesc d = valid_desc();
  d.lights.clear();
  EXPECT_TRUE(Scene(d).lights().empty());
}

TEST(SceneConstructor, RejectsNoMaterials) {
  SceneDesc d = valid_desc();
  d.materials.clear();
  EXPECT_TRUE(ThrowsInputError([&] { Scene s(d); }, "scene: materials: ", {"empty"}));
}

TEST(SceneConstructor, AcceptsCutoffBoundariesAnd180) {
  for (float cutoff : {0.0f, 45.0f, 90.0f, 180.0f}) {
    SceneDesc d = valid_desc();
    d.lights[2].cutoff = cutoff;
    EXPECT_NO_THROW(Scene s(d)) << "cutoff " << cutoff;
  }
}

TEST(SceneConstructor, AcceptsTinyButNonZeroDirection) {
  SceneDesc d = valid_desc();
  d.lights[0].direction = {std::numeric_limits<float>::denorm_min(), 0.0f, 0.0f};
  d.lights[2].direction = {0.0f, 0.0f, -std::numeric_limits<float>::denorm_min()};
  EXPECT_NO_THROW(Scene s(d));
}

TEST(SceneConstructor, AcceptsZeroColoursAndNegativeZero) {
  SceneDesc d = valid_desc();
  d.ambient = {0.0f, -0.0f, 0.0f};
  d.lights[1].color = {0.0f, 0.0f, 0.0f};
  d.materials[0].diffuse = {-0.0f, 0.0f, 0.0f};
  EXPECT_NO_THROW(Scene s(d));
}

TEST(SceneConstructor, AcceptsRangesFromZeroToFltMax) {
  // 0 (and -0) means no range; every positive finite float is a range, subnormals included.
  for (float range : {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(), 1e-30f, 1.0f, 1e30f,
                      std::numeric_limits<float>::max()}) {
    SceneDesc d = valid_desc();
    d.lights[1].range = range;
    d.lights[2].range = range;
    Scene s(d);
    EXPECT_EQ(s.lights()[1].range, range);
    EXPECT_EQ(s.lights()[2].range, range);
  }
}

// Fields a light type does not use are not part of the format and are not checked.
TEST(SceneConstructor, IgnoresFieldsTheLightTypeDoesNotUse) {
  SceneDesc d = valid_desc();
  d.lights[0].position = {kNaN, 0.0f, 0.0f};
  d.lights[0].attenuation = {0.0f, 0.0f, 0.0f};
  d.lights[0].cutoff = 120.0f;
  d.lights[0].range = -kInf;  // directional lights have no distance
  d.lights[1].direction = {0.0f, 0.0f, 0.0f};
  d.lights[1].exponent = -1.0f;
  EXPECT_NO_THROW(Scene s(d));
}

struct RejectCase {
  const char* name;
  std::function<void(SceneDesc&)> mutate;
  std::string message;  // after "scene: "
};

class SceneRejects : public ::testing::TestWithParam<RejectCase> {};

TEST_P(SceneRejects, InConstructorWithPathAndValue) {
  SceneDesc d = valid_desc();
  GetParam().mutate(d);
  EXPECT_TRUE(ThrowsInputError([&] { Scene s(d); }, "scene: " + GetParam().message, {}));
}

TEST_P(SceneRejects, InValidateSceneWithTheGivenSource) {
  SceneDesc d = valid_desc();
  GetParam().mutate(d);
  EXPECT_TRUE(ThrowsInputError([&] { validate_scene(d, "my.json"); },
                               "my.json: " + GetParam().message, {}));
}

const RejectCase kRejectCases[] = {
    {"NaNEye", [](SceneDesc& d) { d.eye[1] = kNaN; }, "eye[1]: nan is not a finite number"},
    {"InfiniteEye", [](SceneDesc& d) { d.eye[2] = -kInf; }, "eye[2]: -inf is not a finite number"},
    {"NegativeSceneAmbient", [](SceneDesc& d) { d.ambient[0] = -0.5f; },
     "ambient[0]: -0.5 is negative"},
    {"NaNSceneAmbient", [](SceneDesc& d) { d.ambient[2] = kNaN; },
     "ambient[2]: nan is not a finite number"},
    {"InvalidSpecularModel", [](SceneDesc& d) { d.specular_model = static_cast<SpecularModel>(7); },
     "specular_model: unknown specular model 7"},
    {"NegativeMaterialAmbient", [](SceneDesc& d) { d.materials[0].ambient[2] = -1.0f; },
     "materials[0].ambient[2]: -1 is negative"},
    {"NegativeMaterialDiffuse", [](SceneDesc& d) { d.materials[0].diffuse[1] = -0.25f; },
     "materials[0].diffuse[1]: -0.25 is negative"},
    {"NegativeMaterialSpecular", [](SceneDesc& d) { d.materials[0].specular[0] = -0.1f; },
     "materials[0].specular[0]: -0.1 is negative"},
    {"NegativeMaterialEmission", [](SceneDesc& d) { d.materials[0].emission[1] = -2.0f; },
     "materials[0].emission[1]: -2 is negative"},
    {"InfiniteMaterialDiffuse", [](SceneDesc& d) { d.materials[0].diffuse[0] = kInf; },
     "materials[0].diffuse[0]: inf is not a finite number"},
    {"NegativeShininess", [](SceneDesc& d) { d.materials[0].shininess = -1.0f; },
     "materials[0].shininess: -1 is negative"},
    {"NaNShininess", [](SceneDesc& d) { d.materials[0].shininess = kNaN; },
     "materials[0].shininess: nan is not a finite number"},
    {"SecondMaterialIsChecked",
     [](SceneDesc& d) {
       d.materials.push_back(d.materials[0]);
       d.materials[1].diffuse[2] = -3.0f;
     },
     "materials[1].diffuse[2]: -3 is negative"},
    {"InvalidLightType", [](SceneDesc& d) { d.lights[1].type = static_cast<LightType>(9); },
     "lights[1].type: unknown light type 9"},
    {"ZeroLengthDirectional",
     [](SceneDesc& d) {
       d.lights[0].direction = {0.0f, 0.0f, 0.0f};
     },
     "lights[0].direction: [0, 0, 0] has zero length"},
    {"ZeroLengthSpot",
     [](SceneDesc& d) {
       d.lights[2].direction = {0.0f, -0.0f, 0.0f};
     },
     "lights[2].direction: [0, -0, 0] has zero length"},
    {"NaNDirection", [](SceneDesc& d) { d.lights[0].direction[0] = kNaN; },
     "lights[0].direction[0]: nan is not a finite number"},
    {"InfinitePointPosition", [](SceneDesc& d) { d.lights[1].position[1] = kInf; },
     "lights[1].position[1]: inf is not a finite number"},
    {"NaNSpotPosition", [](SceneDesc& d) { d.lights[2].position[0] = kNaN; },
     "lights[2].position[0]: nan is not a finite number"},
    {"NegativeLightColor", [](SceneDesc& d) { d.lights[1].color[2] = -8.0f; },
     "lights[1].color[2]: -8 is negative"},
    {"NegativeLightAmbient", [](SceneDesc& d) { d.lights[0].ambient[0] = -0.01f; },
     "lights[0].ambient[0]: -0.01 is negative"},
    {"NegativeAttenuation", [](SceneDesc& d) { d.lights[1].attenuation[1] = -0.1f; },
     "lights[1].attenuation[1]: -0.1 is negative"},
    {"AllZeroPointAttenuation",
     [](SceneDesc& d) {
       d.lights[1].attenuation = {0.0f, 0.0f, 0.0f};
     },
     "lights[1].attenuation: [0, 0, 0] has all three coefficients zero"},
    {"AllZeroSpotAttenuation",
     [](SceneDesc& d) {
       d.lights[2].attenuation = {0.0f, 0.0f, 0.0f};
     },
     "lights[2].attenuation: [0, 0, 0] has all three coefficients zero"},
    {"CutoffAbove90", [](SceneDesc& d) { d.lights[2].cutoff = 120.0f; },
     "lights[2].cutoff: 120 is outside [0, 90] and not 180"},
    {"CutoffJustAbove90", [](SceneDesc& d) { d.lights[2].cutoff = 90.5f; },
     "lights[2].cutoff: 90.5 is outside [0, 90] and not 180"},
    {"NegativeCutoff", [](SceneDesc& d) { d.lights[2].cutoff = -1.0f; },
     "lights[2].cutoff: -1 is outside [0, 90] and not 180"},
    {"CutoffNear180", [](SceneDesc& d) { d.lights[2].cutoff = 179.9f; },
     "lights[2].cutoff: 179.9 is outside [0, 90] and not 180"},
    {"NaNCutoff", [](SceneDesc& d) { d.lights[2].cutoff = kNaN; },
     "lights[2].cutoff: nan is not a finite number"},
    {"NegativeExponent", [](SceneDesc& d) { d.lights[2].exponent = -0.5f; },
     "lights[2].exponent: -0.5 is negative"},
    {"InfiniteExponent", [](SceneDesc& d) { d.lights[2].exponent = kInf; },
     "lights[2].exponent: inf is not a finite number"},
    {"NegativePointRange", [](SceneDesc& d) { d.lights[1].range = -1.0f; },
     "lights[1].range: -1 is negative"},
    {"TinyNegativeSpotRange",
     [](SceneDesc& d) { d.lights[2].range = -std::numeric_limits<float>::denorm_min(); },
     "lights[2].range: -1e-45 is negative"},
    {"NaNPointRange", [](SceneDesc& d) { d.lights[1].range = kNaN; },
     "lights[1].range: nan is not a finite number"},
    {"InfiniteSpotRange", [](SceneDesc& d) { d.lights[2].range = kInf; },
     "lights[2].range: inf is not a finite number"},
    {"SecondPointLightRangeIsChecked",
     [](SceneDesc& d) {
       d.lights.push_back(d.lights[1]);
       d.lights[3].range = -0.5f;
     },
     "lights[3].range: -0.5 is negative"},
};

INSTANTIATE_TEST_SUITE_P(Scene, SceneRejects, ::testing::ValuesIn(kRejectCases),
                         [](const ::testing::TestParamInfo<RejectCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(SceneSetLight, ReplacesTheLight) {
  Scene s(valid_desc());
  Light l = spot();
  l.position = {1.0f, 2.0f, 3.0f};
  l.cutoff = 180.0f;
  s.set_light(2, l);
  EXPECT_EQ(s.lights()[2].position, (Vec3{1.0f, 2.0f, 3.0f}));
  EXPECT_EQ(s.lights()[2].cutoff, 180.0f);
  s.set_light(0, point());
  EXPECT_EQ(s.lights()[0].type, LightType::Point);
  EXPECT_EQ(s.lights().size(), 3u);
}

TEST(SceneSetLight, RejectsAnInvalidLightAndKeepsTheOld) {
  Scene s(valid_desc());
  Light l = spot();
  l.cutoff = 120.0f;
  EXPECT_TRUE(ThrowsInputError([&] { s.set_light(1, l); },
                               "scene: lights[1].cutoff: 120 is outside [0, 90] and not 180", {}));
  EXPECT_EQ(s.lights()[1].type, LightType::Point);

  l = point();
  l.attenuation = {0.0f, 0.0f, 0.0f};
  EXPECT_TRUE(ThrowsInputError([&] { s.set_light(2, l); },
                               "scene: lights[2].attenuation: ", {"all three coefficients zero"}));
  l = directional();
  l.color[0] = kNaN;
  EXPECT_TRUE(ThrowsInputError([&] { s.set_light(0, l); },
                               "scene: lights[0].color[0]: nan is not a finite number", {}));
  EXPECT_EQ(s.lights()[0].color[0], 1.0f);
}

TEST(SceneSetLight, ChangesTheRangeAndRejectsABadOneKeepingTheOld) {
  // Animating a range needs no rebuild, so set_light must check it as the constructor does.
  Scene s(valid_desc());
  Light l = point();
  l.range = 12.5f;
  s.set_light(1, l);
  EXPECT_EQ(s.lights()[1].range, 12.5f);
  l.range = -12.5f;
  EXPECT_TRUE(ThrowsInputError([&] { s.set_light(1, l); },
                               "scene: lights[1].range: -12.5 is negative", {}));
  EXPECT_EQ(s.lights()[1].range, 12.5f);
  l = spot();
  l.range = kNaN;
  EXPECT_TRUE(ThrowsInputError([&] { s.set_light(2, l); },
                               "scene: lights[2].range: nan is not a finite number", {}));
  EXPECT_EQ(s.lights()[2].range, 0.0f);
}

TEST(SceneSetLight, RejectsAnIndexOutOfRange) {
  Scene s(valid_desc());
  EXPECT_TRUE(
      ThrowsInputError([&] { s.set_light(3, point()); }, "scene: lights[3]: ", {"3 lights"}));
}

TEST(SceneSetEye, MovesTheEye) {
  Scene s(valid_desc());
  s.set_eye({-1.0f, 2.5f, 1e30f});
  EXPECT_EQ(s.eye(), (Vec3{-1.0f, 2.5f, 1e30f}));
}

TEST(SceneSetEye, RejectsNonFiniteAndKeepsTheOld) {
  Scene s(valid_desc());
  EXPECT_TRUE(ThrowsInputError(
      [&] {
        s.set_eye({0.0f, kInf, 0.0f});
      },
      "scene: eye[1]: inf is not a finite number", {}));
  EXPECT_EQ(s.eye(), (Vec3{0.0f, 1.0f, 5.0f}));
}

TEST(SceneToString, NamesLightTypesAsInTheFileFormat) {
  EXPECT_STREQ(to_string(LightType::Directional), "directional");
  EXPECT_STREQ(to_string(LightType::Point), "point");
  EXPECT_STREQ(to_string(LightType::Spot), "spot");
}

TEST(SceneToString, NamesSpecularModelsAsInTheFileFormat) {
  EXPECT_STREQ(to_string(SpecularModel::Phong), "phong");
  EXPECT_STREQ(to_string(SpecularModel::Blinn), "blinn");
}

}  // namespace
}  // namespace clshade
