// The JSON scene format: loading, defaults, every rejection, line:column, size, round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/scene.hpp"

namespace clshade {
namespace {

const std::string kDataDir = std::string(CLSHADE_TEST_DATA_DIR) + "/scenes";

// The error message of an InputError from f, or a marker that the test prints on failure.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<threw a non-InputError: ") + e.what() + ">";
  }
  return "<did not throw>";
}

::testing::AssertionResult StartsWith(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "\"" << text << "\" does not start with \"" << prefix << "\"";
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// Bitwise, so that -0 and 0 differ and every digit of a round trip counts.
void ExpectSameVec(const Vec3& a, const Vec3& b, const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bits(a[i]), bits(b[i])) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
  }
}

void ExpectSameScene(const SceneDesc& a, const SceneDesc& b) {
  ExpectSameVec(a.eye, b.eye, "eye");
  ExpectSameVec(a.ambient, b.ambient, "ambient");
  EXPECT_EQ(a.specular_model, b.specular_model);
  EXPECT_EQ(a.clamp, b.clamp);
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    const std::string p = "materials[" + std::to_string(i) + "]";
    const Material& x = a.materials[i];
    const Material& y = b.materials[i];
    EXPECT_EQ(x.name, y.name) << p;
    ExpectSameVec(x.ambient, y.ambient, p + ".ambient");
    ExpectSameVec(x.diffuse, y.diffuse, p + ".diffuse");
    ExpectSameVec(x.specular, y.specular, p + ".specular");
    ExpectSameVec(x.emission, y.emission, p + ".emission");
    EXPECT_EQ(bits(x.shininess), bits(y.shininess)) << p;
  }
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    const std::string p = "lights[" + std::to_string(i) + "]";
    const Light& x = a.lights[i];
    const Light& y = b.lights[i];
    EXPECT_EQ(x.type, y.type) << p;
    ExpectSameVec(x.position, y.position, p + ".position");
    ExpectSameVec(x.direction, y.direction, p + ".direction");
    ExpectSameVec(x.color, y.color, p + ".color");
    ExpectSameVec(x.ambient, y.ambient, p + ".ambient");
    ExpectSameVec(x.attenuation, y.attenuation, p + ".attenuation");
    EXPECT_EQ(bits(x.cutoff), bits(y.cutoff)) << p;
    EXPECT_EQ(bits(x.exponent), bits(y.exponent)) << p;
    EXPECT_EQ(bits(x.range), bits(y.range)) << p << ".range: " << x.range << " vs " << y.range;
  }
}

// A file in the test temp directory, removed when the test ends.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(::testing::TempDir() + "clshade_scene_json_" + std::to_string(::getpid()) + "_" +
              name + ".json") {
    std::ofstream out(path_, std::ios::binary);
    out << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string with_top_for_eye(const std::string& eye) {
  return R"({"eye": )" + eye +
         R"(, "materials": [{"name": "m", "diffuse": [1, 1, 1], "shininess": 1}], "lights": []})";
}

TEST(SceneJsonLoad, ExampleSceneHasTheWrittenValues) {
  const Scene s = Scene::from_json_file(kDataDir + "/example.json");
  EXPECT_EQ(s.eye(), (Vec3{0.0f, 1.0f, 5.0f}));
  EXPECT_EQ(s.ambient(), (Vec3{0.05f, 0.05f, 0.05f}));
  EXPECT_EQ(s.specular_model(), SpecularModel::Phong);
  EXPECT_FALSE(s.clamp());

  ASSERT_EQ(s.materials().size(), 1u);
  const Material& m = s.materials()[0];
  EXPECT_EQ(m.name, "plastic");
  EXPECT_EQ(m.ambient, (Vec3{0.1f, 0.1f, 0.1f}));
  EXPECT_EQ(m.diffuse, (Vec3{0.7f, 0.2f, 0.2f}));
  EXPECT_EQ(m.specular, (Vec3{0.5f, 0.5f, 0.5f}));
  EXPECT_EQ(m.shininess, 32.0f);
  EXPECT_EQ(m.emission, (Vec3{0.0f, 0.0f, 0.0f}));

  ASSERT_EQ(s.lights().size(), 3u);
  const Light& d = s.lights()[0];
  EXPECT_EQ(d.type, LightType::Directional);
  EXPECT_EQ(d.direction, (Vec3{0.0f, -1.0f, -1.0f}));
  EXPECT_EQ(d.color, (Vec3{1.0f, 1.0f, 1.0f}));
  EXPECT_EQ(d.ambient, (Vec3{0.0f, 0.0f, 0.0f}));

  const Light& p = s.lights()[1];
  EXPECT_EQ(p.type, LightType::Point);
  EXPECT_EQ(p.position, (Vec3{2.0f, 3.0f, 1.0f}));
  EXPECT_EQ(p.color, (Vec3{10.0f, 9.0f, 8.0f}));
  EXPECT_EQ(p.ambient, (Vec3{0.0f, 0.0f, 0.0f}));  // default
  EXPECT_EQ(p.attenuation, (Vec3{0.0f, 0.0f, 1.0f}));
  EXPECT_EQ(p.cutoff, 180.0f);  // no cone: unused by point lights

  const Light& sp = s.lights()[2];
  EXPECT_EQ(sp.type, LightType::Spot);
  EXPECT_EQ(sp.position, (Vec3{0.0f, 4.0f, 0.0f}));
  EXPECT_EQ(sp.direction, (Vec3{0.0f, -1.0f, 0.0f}));
  EXPECT_EQ(sp.color, (Vec3{20.0f, 20.0f, 20.0f}));
  EXPECT_EQ(sp.attenuation, (Vec3{1.0f, 0.1f, 0.01f}));
  EXPECT_EQ(sp.cutoff, 30.0f);
  EXPECT_EQ(sp.exponent, 8.0f);
}

TEST(SceneJsonLoad, FileAndStringGiveTheSameScene) {
  std::ifstream in(kDataDir + "/example.json", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  ExpectSameScene(Scene::from_json_file(kDataDir + "/example.json").desc(),
                  Scene::from_json_string(text).desc());
}

TEST(SceneJsonLoad, OptionalKeysTakeTheirDefaults) {
  const Scene s = Scene::from_json_string(R"({
    "eye": [1, 2, 3],
    "materials": [{"name": "m", "diffuse": [0.5, 0.5, 0.5], "shininess": 4}],
    "lights": [
      {"type": "point", "position": [0, 0, 0], "color": [1, 1, 1]},
      {"type": "spot", "position": [0, 0, 0], "direction": [0, 0, -1], "color": [1, 1, 1],
       "cutoff": 180, "exponent": 0}
    ]})");
  EXPECT_EQ(s.ambient(), (Vec3{0.0f, 0.0f, 0.0f}));
  EXPECT_EQ(s.specular_model(), SpecularModel::Phong);
  EXPECT_FALSE(s.clamp());
  const Material& m = s.materials()[0];
  EXPECT_EQ(m.ambient, (Vec3{0.0f, 0.0f, 0.0f}));
  EXPECT_EQ(m.specular, (Vec3{0.0f, 0.0f, 0.0f}));
  EXPECT_EQ(m.emission, (Vec3{0.0f, 0.0f, 0.0f}));
  for (const Light& l : s.lights()) {
    EXPECT_EQ(l.ambient, (Vec3{0.0f, 0.0f, 0.0f}));
    EXPECT_EQ(l.attenuation, (Vec3{0.0f, 0.0f, 1.0f}));
    EXPECT_EQ(bits(l.range), bits(0.0f));  // no range
  }
  EXPECT_EQ(s.lights()[1].cutoff, 180.0f);
}

TEST(SceneJsonLoad, ReadsBlinnClampAndEmptyLights) {
  const Scene s = Scene::from_json_string(
      R"({"eye": [0, 0, 0], "specular_model": "blinn", "clamp": true,
          "materials": [{"name": "", "diffuse": [0, 0, 0], "shininess": 0}], "lights": []})");
  EXPECT_EQ(s.specular_model(), SpecularModel::Blinn);
  EXPECT_TRUE(s.clamp());
  EXPECT_TRUE(s.lights().empty());
}

TEST(SceneJsonLoad, AcceptsTheLargestFloatAsPrinted) {
  // 3.4028235e38 is slightly above FLT_MAX in double but rounds to it.
  const Scene s = Scene::from_json_string(with_top_for_eye("[3.4028235e38, -3.4028235e38, 1e-46]"));
  EXPECT_EQ(s.eye(), (Vec3{FLT_MAX, -FLT_MAX, 0.0f}));
  EXPECT_TRUE(Contains(
      input_error([] { Scene::from_json_string(with_top_for_eye("[0, 3.4028236e38, 0]"), "s"); }),
      "s: eye[1]: 3.4028236e+38 is outside the float32 range"));
}

TEST(SceneJsonLoad, ReadsRangesOnPointAndSpotLights) {
  // Any number that is a positive float: the smallest subnormal, FLT_MAX as printed, integers.
  const Scene s = Scene::from_json_string(R"({
    "eye": [0, 0, 0],
    "materials": [{"name": "m", "diffuse": [1, 1, 1], "shininess": 1}],
    "lights": [
      {"type": "point", "position": [0, 0, 0], "color": [1, 1, 1], "range": 10},
      {"type": "spot", "position": [0, 0, 0], "direction": [0, 0, -1], "color": [1, 1, 1],
       "cutoff": 30, "exponent": 1, "range": 0.1},
      {"type": "point", "position": [0, 0, 0], "color": [1, 1, 1], "range": 1e-45},
      {"type": "spot", "range": 3.4028235e38, "position": [0, 0, 0], "direction": [0, 0, -1],
       "color": [1, 1, 1], "cutoff": 30, "exponent": 1},
      {"type": "point", "position": [0, 0, 0], "color": [1, 1, 1]}
    ]})");
  ASSERT_EQ(s.lights().size(), 5u);
  EXPECT_EQ(bits(s.lights()[0].range), bits(10.0f));
  EXPECT_EQ(bits(s.lights()[1].range), bits(0.1f));
  EXPECT_EQ(bits(s.lights()[2].range), bits(std::numeric_limits<float>::denorm_min()));
  EXPECT_EQ(bits(s.lights()[3].range), bits(FLT_MAX));
  EXPECT_EQ(bits(s.lights()[4].range), bits(0.0f));
}

TEST(SceneJsonLoad, LoadsFiveThousandLights) {
  std::string text = R"({"eye": [0, 0, 0], "materials": [{"name": "m", "diffuse": [1, 1, 1],
      "shininess": 1}], "lights": [)";
  for (int i = 0; i < 5000; ++i) {
    if (i > 0) text += ",\n";
    text += R"({"type": "point", "position": [)" + std::to_string(i) +
            R"(, 1, 2], "color": [1, 1, 1]})";
  }
  text += "]}";
  const Scene s = Scene::from_json_string(text);
  ASSERT_EQ(s.lights().size(), 5000u);
  EXPECT_EQ(s.lights()[0].position[0], 0.0f);
  EXPECT_EQ(s.lights()[1023].position[0], 1023.0f);
  EXPECT_EQ(s.lights()[4999].position[0], 4999.0f);

  // The error path must still name the right index in a long list.
  const std::size_t last = text.rfind("[1, 1, 1]");
  text.replace(last, 9, "[1, -1, 1]");
  EXPECT_TRUE(StartsWith(input_error([&] { Scene::from_json_string(text, "big.json"); }),
                         "big.json: lights[4999].color[1]: -1 is negative"));
}

// A valid spot light in a valid scene; each case breaks one thing.
const char* const kMaterial = R"({"name": "m", "diffuse": [1, 1, 1], "shininess": 1})";
const char* const kPoint = R"({"type": "point", "position": [0, 0, 0], "color": [1, 1, 1]})";

// The light under test becomes lights[1], so messages must carry its index.
std::string with_light(const std::string& light) {
  return std::string(R"({"eye": [0, 0, 0], "materials": [)") + kMaterial + R"(], "lights": [)" +
         kPoint + ",\n" + light + "]}";
}

// The material under test becomes materials[1].
std::string with_material(const std::string& material) {
  return std::string(R"({"eye": [0, 0, 0], "materials": [)") + kMaterial + ", " + material +
         R"(], "lights": []})";
}

// A top-level object from its members.
std::string with_top(const std::string& members) { return "{" + members + "}"; }

const std::string kEye = R"("eye": [0, 0, 0])";
const std::string kMaterials = std::string(R"("materials": [)") + kMaterial + "]";
const std::string kLights = R"("lights": [])";

std::string with_scene_key(const std::string& member) {
  return with_top(kEye + ", " + kMaterials + ", " + kLights + ", " + member);
}

struct RejectCase {
  const char* name;
  std::string json;
  std::string message;  // what follows "<source>: "
};

const RejectCase kRejectCases[] = {
    // Structure
    {"TopLevelArray", "[1, 2]", "expected a JSON object at the top level, got [1,2]"},
    {"TrailingGarbage", with_scene_key(R"("clamp": false} x)"), "1:"},
    {"UnknownTopLevelKey", with_scene_key(R"("eyes": [0, 0, 0])"),
     "eyes: unknown key (allowed: eye, ambient, specular_model, clamp, materials, lights)"},
    {"UnknownMaterialKey", with_material(R"({"name": "x", "diffuse": [1, 1, 1], "shininess": 1,
        "diffuse_colour": [1, 0, 0]})"),
     "materials[1].diffuse_colour: unknown key (allowed: name, ambient, diffuse, specular, "
     "shininess, emission)"},
    {"MisspelledSpotKey", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutof": 30, "exponent": 1})"),
     "lights[1].cutof: unknown key (allowed: type, position, direction, color, ambient, "
     "attenuation, cutoff, exponent, range)"},
    {"SpotKeyOnPointLight",
     with_light(R"({"type": "point", "position": [0, 0, 0], "color": [1, 1, 1], "cutoff": 30})"),
     "lights[1].cutoff: unknown key (allowed: type, position, color, ambient, attenuation, "
     "range)"},
    {"RangeOnDirectionalLight", with_light(R"({"type": "directional", "direction": [0, 0, -1],
        "color": [1, 1, 1], "range": 10})"),
     "lights[1].range: unknown key (allowed: type, direction, color, ambient)"},
    {"DuplicateRange", with_light(R"({"type": "point", "position": [0, 0, 0], "color": [1, 1, 1],
        "range": 10, "range": 20})"),
     "lights[1].range: duplicate key"},
    {"PositionOnDirectionalLight", with_light(R"({"type": "directional", "direction": [0, 0, -1],
        "color": [1, 1, 1], "position": [0, 0, 0]})"),
     "lights[1].position: unknown key (allowed: type, direction, color, ambient)"},
    {"AttenuationOnDirectionalLight", with_light(R"({"type": "directional",
        "direction": [0, 0, -1], "color": [1, 1, 1], "attenuation": [1, 0, 0]})"),
     "lights[1].attenuation: unknown key (allowed: type, direction, color, ambient)"},
    {"DuplicateKey", with_light(R"({"type": "point", "position": [0, 0, 0], "color": [1, 1, 1],
        "color": [2, 2, 2]})"),
     "lights[1].color: duplicate key"},
    {"DuplicateTopLevelKey", with_scene_key(R"("eye": [1, 1, 1])"), "eye: duplicate key"},
    // Missing keys
    {"MissingEye", with_top(kMaterials + ", " + kLights), "missing required key \"eye\""},
    {"MissingMaterials", with_top(kEye + ", " + kLights), "missing required key \"materials\""},
    {"MissingLights", with_top(kEye + ", " + kMaterials), "missing required key \"lights\""},
    {"MissingMaterialName", with_material(R"({"diffuse": [1, 1, 1], "shininess": 1})"),
     "materials[1]: missing required key \"name\""},
    {"MissingMaterialDiffuse", with_material(R"({"name": "x", "shininess": 1})"),
     "materials[1]: missing required key \"diffuse\""},
    {"MissingMaterialShininess", with_material(R"({"name": "x", "diffuse": [1, 1, 1]})"),
     "materials[1]: missing required key \"shininess\""},
    {"MissingLightType", with_light(R"({"position": [0, 0, 0], "color": [1, 1, 1]})"),
     "lights[1]: missing required key \"type\""},
    {"MissingLightColor", with_light(R"({"type": "point", "position": [0, 0, 0]})"),
     "lights[1]: missing required key \"color\""},
    {"MissingDirectionalDirection", with_light(R"({"type": "directional", "color": [1, 1, 1]})"),
     "lights[1]: missing required key \"direction\""},
    {"MissingPointPosition", with_light(R"({"type": "point", "color": [1, 1, 1]})"),
     "lights[1]: missing required key \"position\""},
    {"MissingSpotPosition", with_light(R"({"type": "spot", "direction": [0, 0, -1],
        "color": [1, 1, 1], "cutoff": 30, "exponent": 1})"),
     "lights[1]: missing required key \"position\""},
    {"MissingSpotDirection", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "color": [1, 1, 1], "cutoff": 30, "exponent": 1})"),
     "lights[1]: missing required key \"direction\""},
    {"MissingSpotCutoff", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "exponent": 1})"),
     "lights[1]: missing required key \"cutoff\""},
    {"MissingSpotExponent", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30})"),
     "lights[1]: missing required key \"exponent\""},
    // Types
    {"StringForNumber", with_material(R"({"name": "x", "diffuse": [1, 1, 1], "shininess": "32"})"),
     "materials[1].shininess: expected a number, got \"32\""},
    {"StringInVector", with_material(R"({"name": "x", "diffuse": [1, "0.5", 1], "shininess": 1})"),
     "materials[1].diffuse[1]: expected a number, got \"0.5\""},
    {"BooleanForNumber", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": true, "exponent": 1})"),
     "lights[1].cutoff: expected a number, got true"},
    {"StringForRange", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": "10"})"),
     "lights[1].range: expected a number, got \"10\""},
    {"BooleanForRange", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30, "exponent": 1, "range": true})"),
     "lights[1].range: expected a number, got true"},
    {"NullForRange", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": null})"),
     "lights[1].range: expected a number, got null"},
    {"ArrayForRange", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": [10]})"),
     "lights[1].range: expected a number, got [10]"},
    {"NullInVector",
     with_light(R"({"type": "point", "position": [0, null, 0], "color": [1, 1, 1]})"),
     "lights[1].position[1]: expected a number, got null"},
    {"ObjectForVector",
     with_top(R"("eye": {"x": 0, "y": 0, "z": 0}, )" + kMaterials + ", " + kLights),
     "eye: expected an array of 3 numbers, got {\"x\":0,\"y\":0,\"z\":0}"},
    {"NumberForVector", with_scene_key(R"("ambient": 0.5)"),
     "ambient: expected an array of 3 numbers, got 0.5"},
    {"VectorOfTwo", with_material(R"({"name": "x", "diffuse": [1, 1], "shininess": 1})"),
     "materials[1].diffuse: expected an array of 3 numbers, got [1,1]"},
    {"VectorOfFour",
     with_light(R"({"type": "point", "position": [0, 0, 0, 1], "color": [1, 1, 1]})"),
     "lights[1].position: expected an array of 3 numbers, got [0,0,0,1]"},
    {"NestedArrayInVector", with_scene_key(R"("ambient": [[0], 0, 0])"),
     "ambient[0]: expected a number, got [0]"},
    {"NumberForClamp", with_scene_key(R"("clamp": 1)"), "clamp: expected true or false, got 1"},
    {"StringForClamp", with_scene_key(R"("clamp": "true")"),
     "clamp: expected true or false, got \"true\""},
    {"UnknownSpecularModel", with_scene_key(R"("specular_model": "Blinn-Phong")"),
     "specular_model: \"Blinn-Phong\" is not \"phong\" or \"blinn\""},
    {"NumberForSpecularModel", with_scene_key(R"("specular_model": 1)"),
     "specular_model: expected a string, got 1"},
    {"UnknownLightType", with_light(R"({"type": "area", "color": [1, 1, 1]})"),
     "lights[1].type: \"area\" is not \"directional\", \"point\" or \"spot\""},
    {"NumberForLightType", with_light(R"({"type": 1, "color": [1, 1, 1]})"),
     "lights[1].type: expected a string, got 1"},
    {"NumberForMaterialName", with_material(R"({"name": 7, "diffuse": [1, 1, 1], "shininess": 1})"),
     "materials[1].name: expected a string, got 7"},
    {"ObjectForMaterials", with_top(kEye + R"(, "materials": {"name": "m"}, )" + kLights),
     "materials: expected an array, got {\"name\":\"m\"}"},
    {"ObjectForLights", with_top(kEye + ", " + kMaterials + R"(, "lights": {})"),
     "lights: expected an array, got {}"},
    {"NumberForLight", with_light("3"), "lights[1]: expected an object, got 3"},
    {"ArrayForMaterial", with_material("[1, 2]"), "materials[1]: expected an object, got [1,2]"},
    {"EmptyMaterials", with_top(kEye + R"(, "materials": [], )" + kLights),
     "materials: [] is empty; at least one is required"},
    // Numbers
    {"FloatOverflow",
     with_light(R"({"type": "point", "position": [0, 0, 0], "color": [1e39, 1, 1]})"),
     "lights[1].color[0]: 1e+39 is outside the float32 range"},
    {"NegativeFloatOverflow", with_top(R"("eye": [0, -3.5e38, 0], )" + kMaterials + ", " + kLights),
     "eye[1]: -3.5e+38 is outside the float32 range"},
    {"DoubleOverflow",
     with_light(R"({"type": "point", "position": [0, 0, 1e400], "color": [1, 1, 1]})"),
     "lights[1].position[2]: number overflow parsing '1e400'"},
    {"DoubleOverflowInKey",
     with_material(R"({"name": "x", "diffuse": [1, 1, 1], "shininess": -1e999})"),
     "materials[1].shininess: number overflow parsing '-1e999'"},
    {"RangeOverflow", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": 1e39})"),
     "lights[1].range: 1e+39 is outside the float32 range"},
    {"RangeDoubleOverflow", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": 1e400})"),
     "lights[1].range: number overflow parsing '1e400'"},
    {"NaNLiteral", with_scene_key(R"("ambient": [NaN, 0, 0])"), "malformed JSON"},
    // Values
    {"ZeroDirectional", with_light(R"({"type": "directional", "direction": [0, 0, 0],
        "color": [1, 1, 1]})"),
     "lights[1].direction: [0, 0, 0] has zero length"},
    {"ZeroSpotDirection", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, 0], "color": [1, 1, 1], "cutoff": 30, "exponent": 1})"),
     "lights[1].direction: [0, 0, 0] has zero length"},
    {"NegativeShininess", with_material(R"({"name": "x", "diffuse": [1, 1, 1], "shininess": -2})"),
     "materials[1].shininess: -2 is negative"},
    {"NegativeExponent", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30, "exponent": -1})"),
     "lights[1].exponent: -1 is negative"},
    {"CutoffAbove90", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 120, "exponent": 1})"),
     "lights[1].cutoff: 120 is outside [0, 90] and not 180"},
    {"NegativeCutoff", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": -0.5, "exponent": 1})"),
     "lights[1].cutoff: -0.5 is outside [0, 90] and not 180"},
    {"CutoffAbove180", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 180.5, "exponent": 1})"),
     "lights[1].cutoff: 180.5 is outside [0, 90] and not 180"},
    // A range must be positive: the file says "no range" by leaving the key out.
    {"ZeroRange", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": 0})"),
     "lights[1].range: 0 is not positive; leave \"range\" out for no range"},
    {"ZeroRangeWrittenAsAFloat", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30, "exponent": 1, "range": 0.0})"),
     "lights[1].range: 0 is not positive; leave \"range\" out for no range"},
    {"NegativeZeroRange", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": -0.0})"),
     "lights[1].range: -0 is not positive; leave \"range\" out for no range"},
    {"NegativeRange", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30, "exponent": 1, "range": -5})"),
     "lights[1].range: -5 is not positive; leave \"range\" out for no range"},
    {"RangeThatRoundsToZero", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "range": 1e-50})"),
     "lights[1].range: 1e-50 rounds to 0 as a float32; a range must be > 0"},
    {"NegativeAttenuation", with_light(R"({"type": "point", "position": [0, 0, 0],
        "color": [1, 1, 1], "attenuation": [1, -0.1, 0]})"),
     "lights[1].attenuation[1]: -0.1 is negative"},
    {"AllZeroAttenuation", with_light(R"({"type": "spot", "position": [0, 0, 0],
        "direction": [0, 0, -1], "color": [1, 1, 1], "attenuation": [0, 0, 0], "cutoff": 30,
        "exponent": 1})"),
     "lights[1].attenuation: [0, 0, 0] has all three coefficients zero"},
    {"NegativeLightColor",
     with_light(R"({"type": "point", "position": [0, 0, 0], "color": [1, 1, -1]})"),
     "lights[1].color[2]: -1 is negative"},
    {"NegativeLightAmbient", with_light(R"({"type": "directional", "direction": [0, 0, -1],
        "color": [1, 1, 1], "ambient": [-0.25, 0, 0]})"),
     "lights[1].ambient[0]: -0.25 is negative"},
    {"NegativeSceneAmbient", with_scene_key(R"("ambient": [0, 0, -0.05])"),
     "ambient[2]: -0.05 is negative"},
    {"NegativeMaterialAmbient", with_material(R"({"name": "x", "ambient": [-1, 0, 0],
        "diffuse": [1, 1, 1], "shininess": 1})"),
     "materials[1].ambient[0]: -1 is negative"},
    {"NegativeMaterialDiffuse", with_material(R"({"name": "x", "diffuse": [1, -0.5, 1],
        "shininess": 1})"),
     "materials[1].diffuse[1]: -0.5 is negative"},
    {"NegativeMaterialSpecular", with_material(R"({"name": "x", "diffuse": [1, 1, 1],
        "specular": [0, 0, -3], "shininess": 1})"),
     "materials[1].specular[2]: -3 is negative"},
    {"NegativeMaterialEmission", with_material(R"({"name": "x", "diffuse": [1, 1, 1],
        "shininess": 1, "emission": [0, -7, 0]})"),
     "materials[1].emission[1]: -7 is negative"},
};

class SceneJsonRejects : public ::testing::TestWithParam<RejectCase> {};

TEST_P(SceneJsonRejects, FromStringWithSourcePathAndValue) {
  const std::string msg =
      input_error([&] { Scene::from_json_string(GetParam().json, "scene.json"); });
  EXPECT_TRUE(StartsWith(msg, "scene.json:"));
  EXPECT_TRUE(Contains(msg, GetParam().message));
}

TEST_P(SceneJsonRejects, FromFileWithFilePathAndValue) {
  const TempFile file(GetParam().name, GetParam().json);
  const std::string msg = input_error([&] { Scene::from_json_file(file.path()); });
  EXPECT_TRUE(StartsWith(msg, file.path() + ":"));
  EXPECT_TRUE(Contains(msg, GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(SceneJson, SceneJsonRejects, ::testing::ValuesIn(kRejectCases),
                         [](const ::testing::TestParamInfo<RejectCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(SceneJsonRejects, DefaultSourceNameIsString) {
  EXPECT_TRUE(StartsWith(input_error([] { Scene::from_json_string("[]"); }), "<string>: "));
}

TEST(SceneJsonMalformed, FileErrorHasLineAndColumn) {
  const std::string path = kDataDir + "/malformed.json";
  const std::string msg = input_error([&] { Scene::from_json_file(path); });
  // Line 4, at the last character of the second "0.2" in "[0.7, 0.2 0.2]".
  EXPECT_TRUE(StartsWith(msg, path + ":4:48: malformed JSON: "));
  EXPECT_TRUE(Contains(msg, "expected ']'"));
  EXPECT_FALSE(Contains(msg, "json.exception"));
}

TEST(SceneJsonMalformed, ColumnsCountCharactersNotBytes) {
  // "é" is two bytes in UTF-8 but one column: the "x" is at character 31, byte 32.
  const std::string text = "{\n  \"eye\": [0, 0, 0],\n  \"materials\": [{\"name\": \"\xC3\xA9\", x";
  EXPECT_TRUE(StartsWith(input_error([&] { Scene::from_json_string(text, "s.json"); }),
                         "s.json:3:31: malformed JSON: "));
}

TEST(SceneJsonMalformed, TruncatedFileReportsTheEnd) {
  const std::string text = "{\n  \"eye\": [0, 0";
  EXPECT_TRUE(StartsWith(input_error([&] { Scene::from_json_string(text, "s.json"); }),
                         "s.json:2:15: malformed JSON: "));
}

TEST(SceneJsonMalformed, EmptyInput) {
  EXPECT_TRUE(StartsWith(input_error([] { Scene::from_json_string("", "s.json"); }),
                         "s.json:1:1: malformed JSON: "));
}

TEST(SceneJsonMalformed, CommentsAreNotAllowed) {
  const std::string text = with_scene_key(R"("clamp": false // no
  )");
  EXPECT_TRUE(Contains(input_error([&] { Scene::from_json_string(text, "s.json"); }), "s.json:1:"));
}

TEST(SceneJsonFile, MissingFileNamesThePathAndReason) {
  const std::string path = ::testing::TempDir() + "clshade_no_such_dir/none.json";
  const std::string msg = input_error([&] { Scene::from_json_file(path); });
  EXPECT_TRUE(StartsWith(msg, path + ": "));
  EXPECT_TRUE(Contains(msg, "No such file or directory"));
}

TEST(SceneJsonFile, DirectoryNamesThePathAndReason) {
  const std::string msg = input_error([] { Scene::from_json_file(kDataDir); });
  EXPECT_TRUE(StartsWith(msg, kDataDir + ": "));
  EXPECT_TRUE(Contains(msg, "directory"));
}

std::string nested_arrays(std::size_t depth, bool closed) {
  std::string s(depth, '[');
  if (closed) s += std::string(depth, ']');
  return s;
}

TEST(SceneJsonNesting, HundredThousandArraysAreRejectedNotACrash) {
  for (bool closed : {false, true}) {
    const std::string msg =
        input_error([&] { Scene::from_json_string(nested_arrays(100000, closed), "deep.json"); });
    EXPECT_TRUE(StartsWith(msg, "deep.json:1:65: JSON nested deeper than 64 levels")) << closed;
  }
}

TEST(SceneJsonNesting, DeepObjectsInsideAValidKeyAreRejected) {
  std::string deep;
  for (int i = 0; i < 100000; ++i) deep += "{\"a\":";
  const std::string msg = input_error([&] {
    Scene::from_json_string("{\n\"eye\": " + deep + "0" + std::string(100000, '}') + "}", "d.json");
  });
  EXPECT_TRUE(StartsWith(msg, "d.json:2:"));
  EXPECT_TRUE(Contains(msg, "nested deeper than 64 levels"));
}

TEST(SceneJsonNesting, SixtyFourLevelsReachTheParser) {
  const std::string msg =
      input_error([] { Scene::from_json_string(nested_arrays(64, true), "d.json"); });
  EXPECT_TRUE(StartsWith(msg, "d.json: expected a JSON object at the top level"));
}

TEST(SceneJsonNesting, BracketsInsideStringsDoNotCount) {
  const std::string name = std::string(200, '[') + "\\\"{" + std::string(200, '{');
  const Scene s =
      Scene::from_json_string(R"({"eye": [0, 0, 0], "materials": [{"name": ")" + name +
                              R"(", "diffuse": [1, 1, 1], "shininess": 1}], "lights": []})");
  EXPECT_EQ(s.materials()[0].name, std::string(200, '[') + "\"{" + std::string(200, '{'));
}

TEST(SceneJsonWrite, WritesEveryKeyIncludingDefaults) {
  const std::string text =
      scene_to_json(Scene::from_json_string(with_light(R"({"type": "spot", "position": [0, 0, 0],
          "direction": [0, 0, -1], "color": [1, 1, 1], "cutoff": 30, "exponent": 1})"))
                        .desc());
  for (const char* key :
       {"\"eye\": [0, 0, 0]", "\"ambient\": [0, 0, 0]", "\"specular_model\": \"phong\"",
        "\"clamp\": false", "\"specular\": [0, 0, 0]", "\"emission\": [0, 0, 0]",
        "\"attenuation\": [0, 0, 1]", "\"cutoff\": 30", "\"exponent\": 1"}) {
    EXPECT_TRUE(Contains(text, key));
  }
  // Keys of other light types would make the file unloadable.
  EXPECT_FALSE(Contains(text.substr(0, text.find("spot")), "cutoff"));
}

TEST(SceneJsonWrite, RoundTripsTheExampleScene) {
  const Scene s = Scene::from_json_file(kDataDir + "/example.json");
  ExpectSameScene(Scene::from_json_string(scene_to_json(s.desc())).desc(), s.desc());
}

TEST(SceneJsonWrite, RoundTripsFloatsExactly) {
  SceneDesc d;
  d.eye = {-0.0f, 0.1f, 1.0f / 3.0f};
  d.ambient = {FLT_MAX, std::numeric_limits<float>::denorm_min(), FLT_MIN};
  d.specular_model = SpecularModel::Blinn;
  d.clamp = true;
  Material m;
  m.name = "quote \" backslash \\ newline \n tab \t unicode \xC3\xA9";
  m.diffuse = {16777215.0f, 1e-7f, std::nextafter(1.0f, 2.0f)};
  m.ambient = {std::nextafter(1.0f, 0.0f), 3.0e38f, 1.17549421e-38f};
  m.specular = {0.7f, 0.2f, 0.01f};
  m.emission = {1e10f, 123456.789f, 9.99999944e-11f};
  m.shininess = 1e-30f;
  d.materials = {m, m};
  d.materials[1].name = "";
  Light spot;
  spot.type = LightType::Spot;
  spot.position = {-1e30f, 1e-40f, -2.5e-39f};
  spot.direction = {0.57735026f, -0.57735026f, 0.57735026f};
  spot.attenuation = {0.0f, 0.0f, 1e-38f};
  spot.cutoff = 89.99999f;
  spot.exponent = 0.3f;
  Light dir;
  dir.type = LightType::Directional;
  dir.direction = {1e-45f, 0.0f, -0.0f};
  dir.color = {0.1f, 0.2f, 0.3f};
  dir.ambient = {0.4f, 0.5f, 0.6f};
  Light pt;
  pt.type = LightType::Point;
  pt.position = {-0.1f, 2.0f / 3.0f, 1e20f};
  d.lights = {spot, dir, pt};

  // Random finite bit patterns, over the whole float range.
  std::mt19937 rng(12345);
  for (int i = 0; i < 200; ++i) {
    Light l = pt;
    for (Vec3* v : {&l.position, &l.color, &l.attenuation}) {
      for (float& c : *v) {
        do {
          const std::uint32_t u = rng();
          std::memcpy(&c, &u, sizeof c);
        } while (!std::isfinite(c));
      }
    }
    for (float& c : l.color) c = std::fabs(c);
    for (float& c : l.attenuation) c = std::fabs(c);
    if (l.attenuation == Vec3{0.0f, 0.0f, 0.0f}) l.attenuation[2] = 1.0f;
    d.lights.push_back(l);
  }

  const std::string text = scene_to_json(d);
  ExpectSameScene(Scene::from_json_string(text).desc(), d);
  // Writing what was read gives the same text.
  EXPECT_EQ(scene_to_json(Scene::from_json_string(text).desc()), text);
}

TEST(SceneJsonWrite, WritesRangeOnlyWhereThereIsOne) {
  // JSON has no "none" for a range but an absent key, and directional lights do not take the
  // key at all, so writing either would make the file unloadable.
  SceneDesc d;
  d.materials.resize(1);
  Light with;
  with.type = LightType::Point;
  with.range = 10.0f;
  Light without = with;
  without.type = LightType::Spot;
  without.range = 0.0f;
  Light sun;
  sun.type = LightType::Directional;
  sun.range = 5.0f;  // not part of a directional light: ignored by validation and the writer
  d.lights = {with, without, sun};
  const std::string text = scene_to_json(d);
  EXPECT_TRUE(Contains(text, "\"range\": 10}"));
  EXPECT_EQ(text.find("\"range\""), text.rfind("\"range\"")) << text;
  SceneDesc back = Scene::from_json_string(text).desc();
  EXPECT_EQ(bits(back.lights[2].range), bits(0.0f));
  back.lights[2].range = 5.0f;
  ExpectSameScene(back, d);
}

TEST(SceneJsonWrite, RoundTripsRangesExactly) {
  // Edge values and random positive finite bit patterns over the whole float range, on point
  // and spot lights: every range reads back bit for bit.
  SceneDesc d;
  d.materials.resize(1);
  Light spot;
  spot.type = LightType::Spot;
  spot.cutoff = 45.0f;
  Light pt;
  pt.type = LightType::Point;
  for (float r : {std::numeric_limits<float>::denorm_min(), FLT_MIN, 1.17549421e-38f, 0.1f,
                  1.0f / 3.0f, std::nextafter(1.0f, 2.0f), 16777215.0f, 1e30f, FLT_MAX}) {
    pt.range = r;
    spot.range = r;
    d.lights.push_back(pt);
    d.lights.push_back(spot);
  }
  std::mt19937 rng(20261214);
  for (int i = 0; i < 200; ++i) {
    Light l = i % 2 == 0 ? pt : spot;
    do {
      const std::uint32_t u = rng() & 0x7FFFFFFFu;  // positive
      std::memcpy(&l.range, &u, sizeof l.range);
    } while (!std::isfinite(l.range) || l.range == 0.0f);
    d.lights.push_back(l);
  }
  const std::string text = scene_to_json(d);
  ExpectSameScene(Scene::from_json_string(text).desc(), d);
  EXPECT_EQ(scene_to_json(Scene::from_json_string(text).desc()), text);
}

TEST(SceneJsonWrite, RoundTripsAnEmptyLightList) {
  SceneDesc d;
  d.materials.resize(1);
  const std::string text = scene_to_json(d);
  EXPECT_TRUE(Contains(text, "\"lights\": []"));
  ExpectSameScene(Scene::from_json_string(text).desc(), d);
}

TEST(SceneJsonWrite, RejectsAnInvalidScene) {
  SceneDesc d;
  d.materials.resize(1);
  d.eye[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(StartsWith(input_error([&] { scene_to_json(d); }),
                         "scene: eye[0]: nan is not a finite number"));
}

}  // namespace
}  // namespace clshade
