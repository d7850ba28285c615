#include "json_text.hpp"

#include <charconv>
#include <cstring>
#include <unordered_set>
#include <utility>
#include <vector>

#include "clshade/errors.hpp"
#include "scene_limits.hpp"

namespace clshade::json_text {

namespace {

// Real scenes nest four levels deep; the bound keeps hostile input from exhausting the stack in
// code that recurses over the document.
constexpr int kMaxDepth = 64;

}  // namespace

std::string format_double(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string show(const Json& v) {
  constexpr std::size_t kMax = 60;
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() <= kMax) return s;
  std::size_t cut = kMax;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // UTF-8 safe
  return s.substr(0, cut) + "...";
}

namespace {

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

}  // namespace

// Text from the input as it appears in a message: bytes that are not well-formed UTF-8 written
// as \xNN, so that the message itself is valid UTF-8, and at most `max` characters, so that a
// huge value cannot flood it. `keep_end` keeps the last characters instead of the first.
std::string clip(const std::string& text, std::size_t max, bool keep_end) {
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

namespace {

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

}  // namespace

Json parse(const std::string& text, const std::string& source) {
  check_nesting(text, source);
  Json root;
  PathTracker tracker(source, text, root);
  Json::sax_parse(text, &tracker);
  return root;
}

}  // namespace clshade::json_text
