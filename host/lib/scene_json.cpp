#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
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
#include "scene_limits.hpp"

namespace clshade {

namespace {

// Ordered, so that the first unknown key reported is the first one in the file.
using Json = nlohmann::ordered_json;

// Real scenes nest four levels deep; the bound keeps hostile input from exhausting the stack in
// code that recurses over the document.
constexpr int kMaxDepth = 64;

const char* const kTopKeys[] = {"eye", "ambient", "specular_model", "clamp", "materials", "lights"};
const char* const kMaterialKeys[] = {"name",     "ambient",   "diffuse",
                                     "specular", "shininess", "emission"};
const char* const kDirectionalKeys[] = {"type", "direction", "color", "ambient"};
const char* const kPointKeys[] = {"type", "position", "color", "ambient", "attenuation", "range"};
const char* const kSpotKeys[] = {"type",        "position", "direction", "color", "ambient",
                                 "attenuation", "cutoff",   "exponent",  "range"};

std::string format_double(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// A JSON value as it appears in a message, cut short so a huge array cannot flood it.
std::string show(const Json& v) {
  constexpr std::size_t kMax = 60;
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() <= kMax) return s;
  std::size_t cut = kMax;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // UTF-8 safe
  return s.substr(0, cut) + "...";
}

// Text from the input as it appears in a message: invalid UTF-8 bytes written as \xNN, so that
// the message itself is valid UTF-8, and at most `max` characters, so that a huge value cannot
// flood it. `keep_end` keeps the last characters instead of the first.
// Length of the well-formed UTF-8 sequence at text[i] (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF), or 0.
std::size_t utf8_length(const std::string& text, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char c = at(0);
  std::size_t len = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + len > text.size() || at(1) < lo || at(1) > hi) return 0;
  for (std::size_t k = 2; k < len; ++k) {
    if ((at(k) & 0xC0) != 0x80) return 0;
  }
  return len;
}

// Text from the input as it appears in a message: bytes that are not well-formed UTF-8 written
// as \xNN, so that the message itself is valid UTF-8, and at most `max` characters, so that a
// huge value cannot flood it. `keep_end` keeps the last characters instead of the first.
std::string clip(const std::string& text, std::size_t max = 60, bool keep_end = false) {
  std::size_t i = 0;
  bool cut = false;
  if (keep_end && text.size() > 4 * (max + 1)) {
    // Only the tail is shown: start at a character boundary near its beginning.
    i = text.size() - 4 * (max + 1);
    for (int k = 0; k < 3 && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80; ++k) ++i;
    cut = true;
  }
  std::vector<std::string> chars;
  while (i < text.size()) {
    const std::size_t len = utf8_length(text, i);
    if (len == 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(text[i]));
      chars.emplace_back(buf);
      ++i;
    } else {
      chars.emplace_back(text, i, len);
      i += len;
    }
    // Enough to know whether anything was cut; a huge value is not walked to its end.
    if (!keep_end && chars.size() > max) break;
  }
  std::string out;
  if (keep_end) {
    const std::size_t first = chars.size() > max ? chars.size() - max : 0;
    if (cut || first > 0) out = "...";
    for (std::size_t k = first; k < chars.size(); ++k) out += chars[k];
  } else {
    for (std::size_t k = 0; k < chars.size() && k < max; ++k) out += chars[k];
    if (chars.size() > max) out += "...";
  }
  return out;
}

constexpr char kBom[] = "\xEF\xBB\xBF";

struct LineColumn {
  std::size_t line;
  std::size_t column;
};

// 1-based line and column of a byte offset; columns count UTF-8 characters, as editors do, and a
// byte order mark, which editors do not show, is not counted.
LineColumn line_column(const std::string& text, std::size_t offset) {
  if (offset > text.size()) offset = text.size();
  LineColumn lc{1, 1};
  const std::size_t first = text.compare(0, 3, kBom) == 0 && offset >= 3 ? 3 : 0;
  for (std::size_t i = first; i < offset; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++lc.line;
      lc.column = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++lc.column;
    }
  }
  return lc;
}

std::string located(const std::string& source, const std::string& text, std::size_t offset) {
  const LineColumn lc = line_column(text, offset);
  return source + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.column);
}

// Rejects deep nesting before nlohmann sees the text. Brackets inside strings do not count.
// Also rejects NUL bytes, which JSON never allows and which nlohmann takes for the end of the
// input: "{...}\0garbage" would otherwise load.
void check_nesting(const std::string& text, const std::string& source) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\0') {
      throw InputError(located(source, text, i) + ": malformed JSON: NUL byte");
    }
    if (in_string) {
      if (c == '\\') {
        if (i + 1 < text.size() && text[i + 1] == '\0') continue;  // reported as a NUL above
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) {
        throw InputError(located(source, text, i) + ": JSON nested deeper than " +
                         std::to_string(kMaxDepth) + " levels");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// Drops nlohmann's "[json.exception.<kind>.<id>] " tag and any "parse error at ...: " prefix,
// and clips the input it quotes ("last read: '...'", "parsing '...'"), which can be the whole of
// a 50 MB string.
std::string nlohmann_reason(const std::string& what) {
  std::string reason = what;
  if (!reason.empty() && reason[0] == '[') {
    const std::size_t close = reason.find("] ");
    if (close != std::string::npos) reason = reason.substr(close + 2);
  }
  if (reason.rfind("parse error", 0) == 0) {
    const std::size_t colon = reason.find(": ");
    if (colon != std::string::npos) reason = reason.substr(colon + 2);
  }
  for (const char* quote : {"last read: '", "parsing '"}) {
    const std::size_t open = reason.find(quote);
    if (open == std::string::npos) continue;
    const std::size_t begin = open + std::strlen(quote);
    // The quoted text may itself hold quotes: it ends at the last "'" before "; expected ...".
    std::size_t close = reason.rfind("'; expected ");
    if (close == std::string::npos || close < begin) close = reason.rfind('\'');
    if (close == std::string::npos || close < begin) continue;
    // Where the parser stopped is at the end of "last read"; a number reads best from its start.
    const bool keep_end = quote[0] == 'l';
    reason = reason.substr(0, begin) + clip(reason.substr(begin, close - begin), 40, keep_end) +
             reason.substr(close);
    break;
  }
  return reason;
}

// Builds the document as nlohmann's own parser does, following the JSON path as it goes, to
// report duplicate keys (nlohmann keeps the last of them, and a repeated key is almost always a
// mistake), number overflow (which nlohmann reports without a position) and syntax errors with
// line and column, and to stop at too many lights before building them. Not nlohmann's callback
// parser: it rescans the parent array after every element, so a 100000-light scene took
// seconds and a million-light one minutes.
class PathTracker {
 public:
  PathTracker(const std::string& source, const std::string& text, Json& root)
      : source_(source), text_(text), dom_(root) {}

  bool null() { return scalar() && dom_.null(); }
  bool boolean(bool v) { return scalar() && dom_.boolean(v); }
  bool number_integer(Json::number_integer_t v) { return scalar() && dom_.number_integer(v); }
  bool number_unsigned(Json::number_unsigned_t v) { return scalar() && dom_.number_unsigned(v); }
  bool number_float(Json::number_float_t v, const Json::string_t& text) {
    return scalar() && dom_.number_float(v, text);
  }
  bool string(Json::string_t& v) { return scalar() && dom_.string(v); }
  bool binary(Json::binary_t& v) { return scalar() && dom_.binary(v); }

  bool start_object(std::size_t n) {
    start_element();
    frames_.push_back(Frame{true, {}, {}, 0});
    return dom_.start_object(n);
  }
  bool key(Json::string_t& key) {
    Frame& top = frames_.back();
    top.key = key;
    if (!top.keys.insert(key).second) {
      throw InputError(source_ + ": " + path() + ": duplicate key");
    }
    return dom_.key(key);
  }
  bool end_object() {
    frames_.pop_back();
    return element_done() && dom_.end_object();
  }
  bool start_array(std::size_t n) {
    start_element();
    frames_.push_back(Frame{false, {}, {}, 0});
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return element_done() && dom_.end_array();
  }

  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) {
    if (e.id == 406) {
      // Number overflow ("1e400") is the one non-syntax error the parser raises.
      const std::string p = path();
      throw InputError(source_ + ": " + (p.empty() ? "" : p + ": ") + nlohmann_reason(e.what()));
    }
    // position is 1-based: the last character read.
    const std::size_t offset = position > 0 ? position - 1 : 0;
    throw InputError(located(source_, text_, offset) +
                     ": malformed JSON: " + nlohmann_reason(e.what()));
  }

  // The path of the value being parsed; empty at the top level.
  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.object) {
        if (!p.empty()) p += '.';
        p += clip(f.key);
      } else {
        p += "[" + std::to_string(f.index) + "]";
      }
    }
    return p;
  }

 private:
  struct Frame {
    bool object;
    std::unordered_set<std::string> keys;
    std::string key;
    std::size_t index;
  };

  // A value in the top-level "lights" array is about to start.
  bool in_lights() const {
    return frames_.size() == 2 && frames_[0].object && frames_[0].key == "lights" &&
           !frames_[1].object;
  }

  void start_element() {
    if (in_lights() && frames_[1].index >= kMaxLights) {
      throw InputError(source_ + ": lights: more than " + std::to_string(kMaxLights) +
                       " lights (the limit)");
    }
  }

  bool scalar() {
    start_element();
    return element_done();
  }

  bool element_done() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    return true;
  }

  const std::string& source_;
  const std::string& text_;
  std::vector<Frame> frames_;
  nlohmann::detail::json_sax_dom_parser<Json> dom_;
};

Json parse(const std::string& text, const std::string& source) {
  check_nesting(text, source);
  Json root;
  PathTracker tracker(source, text, root);
  Json::sax_parse(text, &tracker);
  return root;
}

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

std::string read_file(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(path + ": cannot open: " + os_reason(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, file.get())) > 0) text.append(buf, n);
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
