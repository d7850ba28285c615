// Scenes: lights, materials, the eye and the global ambient light, validated on construction.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace clshade {

using Vec3 = std::array<float, 3>;

enum class LightType { Directional, Point, Spot };
enum class SpecularModel { Phong, Blinn };

struct Light {
  LightType type = LightType::Point;
  Vec3 position{0.0f, 0.0f, 0.0f};    // point and spot lights
  Vec3 direction{0.0f, 0.0f, -1.0f};  // directional (where light travels) and spot (cone axis)
  Vec3 color{1.0f, 1.0f, 1.0f};
  Vec3 ambient{0.0f, 0.0f, 0.0f};      // the light's own ambient colour a_i
  Vec3 attenuation{0.0f, 0.0f, 1.0f};  // (k_c, k_l, k_q); point and spot lights
  float cutoff = 180.0f;               // spot cone half-angle in degrees: [0, 90], or 180 (no cone)
  float exponent = 0.0f;               // spot falloff exponent, >= 0
  // Point and spot lights: > 0 multiplies the attenuation by the window
  // clamp(1 - (d / range)^4, 0, 1)^2, which is exactly 0 at and beyond `range`, so culling the
  // light there is exact. 0 (the default): no range, the plain model.
  float range = 0.0f;
};

// A spot light with a cutoff below 180 degrees; a cutoff of 180 means no cone (and the light
// shades exactly as a point light).
bool has_cone(const Light& light);
// A point or spot light with a range (Light::range > 0); directional lights have none.
bool has_range(const Light& light);

struct Material {
  std::string name;
  Vec3 ambient{0.0f, 0.0f, 0.0f};
  Vec3 diffuse{0.0f, 0.0f, 0.0f};
  Vec3 specular{0.0f, 0.0f, 0.0f};
  Vec3 emission{0.0f, 0.0f, 0.0f};
  float shininess = 0.0f;
};

// Plain data; becomes a Scene once validated.
struct SceneDesc {
  Vec3 eye{0.0f, 0.0f, 0.0f};
  Vec3 ambient{0.0f, 0.0f, 0.0f};  // global ambient light c_a
  SpecularModel specular_model = SpecularModel::Phong;
  bool clamp = false;  // clamp the final colour to [0, 1]; off means linear HDR output
  std::vector<Material> materials;
  std::vector<Light> lights;
};

// A validated scene. Construction throws InputError naming the offending field
// (e.g. "lights[3].cutoff: 120 is outside [0, 90] and not 180").
class Scene {
 public:
  explicit Scene(SceneDesc desc);

  // Loads the JSON scene format (docs/SCENE_FORMAT.md). Errors name the file, the line and column
  // for malformed JSON, or the JSON path of the bad value.
  static Scene from_json_file(const std::string& path);
  static Scene from_json_string(const std::string& text,
                                const std::string& source_name = "<string>");

  const SceneDesc& desc() const { return desc_; }
  const Vec3& eye() const { return desc_.eye; }
  const Vec3& ambient() const { return desc_.ambient; }
  SpecularModel specular_model() const { return desc_.specular_model; }
  bool clamp() const { return desc_.clamp; }
  const std::vector<Material>& materials() const { return desc_.materials; }
  const std::vector<Light>& lights() const { return desc_.lights; }

  // Replaces one light (animation) after validating it; the kernels need no rebuild.
  void set_light(std::size_t index, const Light& light);
  void set_eye(const Vec3& eye);

 private:
  SceneDesc desc_;
};

// Throws InputError if desc is not a valid scene; `source` prefixes messages (e.g. a file name).
void validate_scene(const SceneDesc& desc, const std::string& source = "scene");

// Serialises a scene back to the JSON format (every key written, defaults included).
std::string scene_to_json(const SceneDesc& desc);

const char* to_string(LightType type);
const char* to_string(SpecularModel model);

// Names of the scenes built into the library ("default").
std::vector<std::string> embedded_scene_names();
// Returns the embedded scene of that name; throws InputError for an unknown name.
Scene embedded_scene(const std::string& name);

}  // namespace clshade
