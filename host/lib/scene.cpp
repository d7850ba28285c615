#include "clshade/scene.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <utility>

#include "clshade/errors.hpp"
#include "scene_limits.hpp"

namespace clshade {

namespace {

// Shortest text that reads back as the same float, so messages show what the user wrote.
std::string format_float(float v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string format_vec(const Vec3& v) {
  return "[" + format_float(v[0]) + ", " + format_float(v[1]) + ", " + format_float(v[2]) + "]";
}

[[noreturn]] void fail(const std::string& source, const std::string& path,
                       const std::string& what) {
  throw InputError(source + ": " + path + ": " + what);
}

std::string element(const std::string& path, int i) { return path + "[" + std::to_string(i) + "]"; }

void check_finite(float v, const std::string& source, const std::string& path) {
  if (!std::isfinite(v)) fail(source, path, format_float(v) + " is not a finite number");
}

void check_non_negative(float v, const std::string& source, const std::string& path) {
  check_finite(v, source, path);
  if (v < 0.0f) fail(source, path, format_float(v) + " is negative");
}

void check_finite(const Vec3& v, const std::string& source, const std::string& path) {
  for (int i = 0; i < 3; ++i) check_finite(v[i], source, element(path, i));
}

void check_non_negative(const Vec3& v, const std::string& source, const std::string& path) {
  for (int i = 0; i < 3; ++i) check_non_negative(v[i], source, element(path, i));
}

void check_direction(const Vec3& v, const std::string& source, const std::string& path) {
  check_finite(v, source, path);
  // In double, no non-zero float vector has a length that underflows or overflows.
  double len2 = 0.0;
  for (float c : v) len2 += static_cast<double>(c) * c;
  if (len2 == 0.0) fail(source, path, format_vec(v) + " has zero length");
}

void validate_material(const Material& m, const std::string& source, const std::string& path) {
  check_non_negative(m.ambient, source, path + ".ambient");
  check_non_negative(m.diffuse, source, path + ".diffuse");
  check_non_negative(m.specular, source, path + ".specular");
  check_non_negative(m.shininess, source, path + ".shininess");
  check_non_negative(m.emission, source, path + ".emission");
}

// Only the fields the light's type uses are checked: the others are ignored by the shader and
// are not part of the file format.
void validate_light(const Light& l, const std::string& source, const std::string& path) {
  if (l.type != LightType::Directional && l.type != LightType::Point && l.type != LightType::Spot) {
    fail(source, path + ".type", "unknown light type " + std::to_string(static_cast<int>(l.type)));
  }
  const bool positional = l.type != LightType::Directional;
  if (positional) check_finite(l.position, source, path + ".position");
  if (l.type != LightType::Point) check_direction(l.direction, source, path + ".direction");
  check_non_negative(l.color, source, path + ".color");
  check_non_negative(l.ambient, source, path + ".ambient");
  if (positional) {
    check_non_negative(l.attenuation, source, path + ".attenuation");
    if (l.attenuation[0] == 0.0f && l.attenuation[1] == 0.0f && l.attenuation[2] == 0.0f) {
      fail(source, path + ".attenuation",
           format_vec(l.attenuation) + " has all three coefficients zero");
    }
    // 0 means no range; any positive float, subnormals included, is a range.
    check_non_negative(l.range, source, path + ".range");
  }
  if (l.type == LightType::Spot) {
    const std::string cutoff_path = path + ".cutoff";
    check_finite(l.cutoff, source, cutoff_path);
    if (!(l.cutoff >= 0.0f && l.cutoff <= 90.0f) && l.cutoff != 180.0f) {
      fail(source, cutoff_path, format_float(l.cutoff) + " is outside [0, 90] and not 180");
    }
    check_non_negative(l.exponent, source, path + ".exponent");
  }
}

std::string light_path(std::size_t i) { return "lights[" + std::to_string(i) + "]"; }

}  // namespace

void validate_scene(const SceneDesc& desc, const std::string& source) {
  check_finite(desc.eye, source, "eye");
  check_non_negative(desc.ambient, source, "ambient");
  if (desc.specular_model != SpecularModel::Phong && desc.specular_model != SpecularModel::Blinn) {
    fail(source, "specular_model",
         "unknown specular model " + std::to_string(static_cast<int>(desc.specular_model)));
  }
  // Samples without material indices use material 0, so there must be one.
  if (desc.materials.empty()) fail(source, "materials", "[] is empty; at least one is required");
  for (std::size_t i = 0; i < desc.materials.size(); ++i) {
    validate_material(desc.materials[i], source, "materials[" + std::to_string(i) + "]");
  }
  if (desc.lights.size() > kMaxLights) {
    fail(source, "lights",
         std::to_string(desc.lights.size()) + " lights is more than " + std::to_string(kMaxLights) +
             " (the limit)");
  }
  for (std::size_t i = 0; i < desc.lights.size(); ++i) {
    validate_light(desc.lights[i], source, light_path(i));
  }
}

Scene::Scene(SceneDesc desc) : desc_(std::move(desc)) { validate_scene(desc_); }

void Scene::set_light(std::size_t index, const Light& light) {
  if (index >= desc_.lights.size()) {
    fail("scene", light_path(index),
         "index out of range (the scene has " + std::to_string(desc_.lights.size()) + " lights)");
  }
  validate_light(light, "scene", light_path(index));
  desc_.lights[index] = light;
}

void Scene::set_eye(const Vec3& eye) {
  check_finite(eye, "scene", "eye");
  desc_.eye = eye;
}

bool has_cone(const Light& light) {
  return light.type == LightType::Spot && light.cutoff != 180.0f;
}

bool has_range(const Light& light) {
  return light.type != LightType::Directional && light.range > 0.0f;
}

const char* to_string(LightType type) {
  switch (type) {
    case LightType::Directional:
      return "directional";
    case LightType::Point:
      return "point";
    case LightType::Spot:
      return "spot";
  }
  return "unknown";
}

const char* to_string(SpecularModel model) {
  switch (model) {
    case SpecularModel::Phong:
      return "phong";
    case SpecularModel::Blinn:
      return "blinn";
  }
  return "unknown";
}

}  // namespace clshade
