#include <sys/stat.h>

#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <unordered_set>
#include <utility>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/scene.hpp"
#include "json_text.hpp"
#include "scene_limits.hpp"

namespace clshade {

namespace {

using json_text::clip;
using json_text::format_double;
using json_text::Json;
using json_text::parse;
using json_text::show;

const char* const kTopKeys[] = {"eye", "ambient", "specular_model", "clamp", "materials", "lights"};
const char* const kMaterialKeys[] = {"name",     "ambient",   "diffuse",
                                     "specular", "shininess", "emission"};
const char* const kDirectionalKeys[] = {"type", "direction", "color", "ambient"};
const char* const kPointKeys[] = {"type", "position", "color", "ambient", "attenuation", "range"};
const char* const kSpotKeys[] = {"type",        "position", "direction", "color", "ambient",
                                 "attenuation", "cutoff",   "exponent",  "range"};

class Decoder {
 public:
  explicit Decoder(const std::string& source) : source_(source) {}

  SceneDesc scene(const Json& root) {
    if (!root.is_object()) {
      throw InputError(source_ + ": expected a JSON object at the top level, got " + show(root));
    }
    check_keys(root, "", kTopKeys);
    SceneDesc desc;
    desc.eye = vec3(required(root, "", "eye"), "eye");
    if (const Json* v = optional(root, "ambient")) desc.ambient = vec3(*v, "ambient");
    if (const Json* v = optional(root, "specular_model")) {
      const std::string& name = string(*v, "specular_model");
      if (name == "phong") {
        desc.specular_model = SpecularModel::Phong;
      } else if (name == "blinn") {
        desc.specular_model = SpecularModel::Blinn;
      } else {
        fail("specular_model", show(*v) + " is not \"phong\" or \"blinn\"");
      }
    }
    if (const Json* v = optional(root, "clamp")) {
      if (!v->is_boolean()) fail("clamp", "expected true or false, got " + show(*v));
      desc.clamp = v->get<bool>();
    }
    const Json& materials = array(required(root, "", "materials"), "materials");
    if (materials.empty()) fail("materials", "[] is empty; at least one is required");
    desc.materials.reserve(materials.size());
    for (std::size_t i = 0; i < materials.size(); ++i) {
      desc.materials.push_back(material(materials[i], "materials[" + std::to_string(i) + "]"));
    }
    const Json& lights = array(required(root, "", "lights"), "lights");
    desc.lights.reserve(lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
      desc.lights.push_back(light(lights[i], "lights[" + std::to_string(i) + "]"));
    }
    return desc;
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError(source_ + ": " + path + ": " + what);
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

  template <std::size_t N>
  void check_keys(const Json& object, const std::string& path, const char* const (&allowed)[N]) {
    for (const auto& item : object.items()) {
      bool known = false;
      for (const char* k : allowed) known = known || item.key() == k;
      if (known) continue;
      std::string list;
      for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
      const std::string key = clip(item.key());
      const std::string where = path.empty() ? key : path + "." + key;
      fail(where, "unknown key (allowed: " + list + ")");
    }
  }

  const Json* optional(const Json& object, const char* key) const {
    auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }

  const Json& required(const Json& object, const std::string& path, const char* key) const {
    const Json* v = optional(object, key);
    if (v == nullptr) {
      const std::string msg = std::string("missing required key \"") + key + "\"";
      if (path.empty()) throw InputError(source_ + ": " + msg);
      fail(path, msg);
    }
    return *v;
  }

  const Json& object(const Json& v, const std::string& path) const {
    if (!v.is_object()) fail(path, "expected an object, got " + show(v));
    return v;
  }

  const Json& array(const Json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array, got " + show(v));
    return v;
  }

  const std::string& string(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, got " + show(v));
    return v.get_ref<const std::string&>();
  }

  // Every value is stored as float32, so the range check is against float, not double. Values
  // just above FLT_MAX that round to it (FLT_MAX printed with 8 digits) are accepted.
  float number(const Json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number, got " + show(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, format_double(d) + " is not a finite number");
    constexpr double kRoundsToInfinity = 0x1.ffffffp127;  // FLT_MAX + half an ulp
    if (std::fabs(d) >= kRoundsToInfinity) {
      fail(path, format_double(d) + " is outside the float32 range");
    }
    if (std::fabs(d) > FLT_MAX) return d > 0 ? FLT_MAX : -FLT_MAX;  // the cast would be undefined
    return static_cast<float>(d);
  }

  // The file has no way to say "no range" but leaving the key out, so 0 is an error rather than
  // a silent "none"; so is a value that rounds to 0 as a float, which would turn a tiny range
  // into no range at all.
  float range(const Json& v, const std::string& path) const {
    const float r = number(v, path);
    if (r > 0.0f) return r;
    const double d = v.get<double>();
    if (d > 0.0) fail(path, format_double(d) + " rounds to 0 as a float32; a range must be > 0");
    fail(path, format_double(d) + " is not positive; leave \"range\" out for no range");
  }

  Vec3 vec3(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3)
      fail(path, "expected an array of 3 numbers, got " + show(v));
    Vec3 out{};
    for (std::size_t i = 0; i < 3; ++i) {
      out[i] = number(v[i], path + "[" + std::to_string(i) + "]");
    }
    return out;
  }

  Material material(const Json& v, const std::string& path) {
    object(v, path);
    check_keys(v, path, kMaterialKeys);
    Material m;
    m.name = string(required(v, path, "name"), join(path, "name"));
    if (const Json* a = optional(v, "ambient")) m.ambient = vec3(*a, join(path, "ambient"));
    m.diffuse = vec3(required(v, path, "diffuse"), join(path, "diffuse"));
    if (const Json* s = optional(v, "specular")) m.specular = vec3(*s, join(path, "specular"));
    m.shininess = number(required(v, path, "shininess"), join(path, "shininess"));
    if (const Json* e = optional(v, "emission")) m.emission = vec3(*e, join(path, "emission"));
    return m;
  }

  Light light(const Json& v, const std::string& path) {
    object(v, path);
    const Json& type = required(v, path, "type");
    const std::string& name = string(type, join(path, "type"));
    Light l;
    if (name == "directional") {
      l.type = LightType::Directional;
      check_keys(v, path, kDirectionalKeys);
    } else if (name == "point") {
      l.type = LightType::Point;
      check_keys(v, path, kPointKeys);
    } else if (name == "spot") {
      l.type = LightType::Spot;
      check_keys(v, path, kSpotKeys);
    } else {
      fail(join(path, "type"), show(type) + " is not \"directional\", \"point\" or \"spot\"");
    }
    if (l.type != LightType::Directional) {
      l.position = vec3(required(v, path, "position"), join(path, "position"));
    }
    if (l.type != LightType::Point) {
      l.direction = vec3(required(v, path, "direction"), join(path, "direction"));
    }
    l.color = vec3(required(v, path, "color"), join(path, "color"));
    if (const Json* a = optional(v, "ambient")) l.ambient = vec3(*a, join(path, "ambient"));
    if (l.type != LightType::Directional) {
      if (const Json* a = optional(v, "attenuation")) {
        l.attenuation = vec3(*a, join(path, "attenuation"));
      }
    }
    if (l.type == LightType::Spot) {
      l.cutoff = number(required(v, path, "cutoff"), join(path, "cutoff"));
      l.exponent = number(required(v, path, "exponent"), join(path, "exponent"));
    }
    if (l.type != LightType::Directional) {
      if (const Json* r = optional(v, "range")) l.range = range(*r, join(path, "range"));
    }
    return l;
  }

  const std::string& source_;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string os_reason(int err) { return std::error_code(err, std::generic_category()).message(); }

[[noreturn]] void throw_too_large(const std::string& path) {
  throw InputError(path + ": larger than " + std::to_string(kMaxSceneFileBytes >> 20) +
                   " MiB, the limit for a scene file");
}

// The whole file, up to kMaxSceneFileBytes. A regular file's size is checked before reading;
// anything else (a pipe, a device) is read until its end, or until it passes the limit.
std::string read_file(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path + ": cannot open: " + os_reason(errno));
  struct stat st {};
  if (::fstat(::fileno(file.get()), &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<std::uintmax_t>(st.st_size) > kMaxSceneFileBytes)
    throw_too_large(path);
  std::string text;
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, file.get())) > 0) {
    if (n > kMaxSceneFileBytes - text.size()) throw_too_large(path);
    text.append(buf, n);
  }
  if (std::ferror(file.get())) throw InputError(path + ": cannot read: " + os_reason(errno));
  return text;
}

// Shortest text that the loader (nlohmann, via double) reads back as exactly this float.
std::string format_exact(float v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  double back = 0.0;
  std::from_chars(s.data(), s.data() + s.size(), back);
  // Reading as double then narrowing rounds twice; nine digits never land near a tie.
  if (static_cast<float>(back) != v) {
    res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, 8);
    s.assign(buf, res.ptr);
  }
  // "-0" would be read as the integer 0 and lose its sign.
  if (s == "-0") s = "-0.0";
  return s;
}

std::string vec_text(const Vec3& v) {
  return "[" + format_exact(v[0]) + ", " + format_exact(v[1]) + ", " + format_exact(v[2]) + "]";
}

void write_vec(std::string& out, const char* key, const Vec3& v) {
  out += ", \"";
  out += key;
  out += "\": " + vec_text(v);
}

void write_number(std::string& out, const char* key, float v) {
  out += ", \"";
  out += key;
  out += "\": " + format_exact(v);
}

}  // namespace

Scene Scene::from_json_file(const std::string& path) {
  return from_json_string(read_file(path), path);
}

Scene Scene::from_json_string(const std::string& text, const std::string& source_name) {
  SceneDesc desc = Decoder(source_name).scene(parse(text, source_name));
  validate_scene(desc, source_name);
  return Scene(std::move(desc));
}

std::string scene_to_json(const SceneDesc& desc) {
  // An invalid scene would write a file the loader rejects.
  validate_scene(desc);
  std::string out = "{\n  \"eye\": " + vec_text(desc.eye);
  out += ",\n  \"ambient\": " + vec_text(desc.ambient);
  out += ",\n  \"specular_model\": \"";
  out += to_string(desc.specular_model);
  out += "\",\n  \"clamp\": ";
  out += desc.clamp ? "true" : "false";
  out += ",\n  \"materials\": [";
  for (std::size_t i = 0; i < desc.materials.size(); ++i) {
    const Material& m = desc.materials[i];
    out += i == 0 ? "\n    {\"name\": " : ",\n    {\"name\": ";
    out += Json(m.name).dump(-1, ' ', false, Json::error_handler_t::replace);
    write_vec(out, "ambient", m.ambient);
    write_vec(out, "diffuse", m.diffuse);
    write_vec(out, "specular", m.specular);
    write_number(out, "shininess", m.shininess);
    write_vec(out, "emission", m.emission);
    out += "}";
  }
  out += "\n  ],\n  \"lights\": [";
  for (std::size_t i = 0; i < desc.lights.size(); ++i) {
    const Light& l = desc.lights[i];
    out += i == 0 ? "\n    {\"type\": \"" : ",\n    {\"type\": \"";
    out += to_string(l.type);
    out += "\"";
    if (l.type != LightType::Directional) write_vec(out, "position", l.position);
    if (l.type != LightType::Point) write_vec(out, "direction", l.direction);
    write_vec(out, "color", l.color);
    write_vec(out, "ambient", l.ambient);
    if (l.type != LightType::Directional) write_vec(out, "attenuation", l.attenuation);
    if (l.type == LightType::Spot) {
      write_number(out, "cutoff", l.cutoff);
      write_number(out, "exponent", l.exponent);
    }
    // Only a real range: the format spells "no range" by leaving the key out.
    if (l.type != LightType::Directional && l.range > 0.0f) write_number(out, "range", l.range);
    out += "}";
  }
  out += desc.lights.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

}  // namespace clshade
