// JSON text of the scene format: parsed with the line, column and path of every error in its
// message, and the pieces such messages are made of. scene_json.cpp turns the document into a
// SceneDesc.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace clshade::json_text {

// Ordered, so that the first unknown key reported is the first one in the file.
using Json = nlohmann::ordered_json;

// The document in `text`; `source` (a path or "<string>") starts every message. Throws
// InputError for malformed JSON, duplicate keys, numbers out of range, nesting deeper than 64
// levels and more lights than the limit (scene_limits.hpp), before building the rest.
Json parse(const std::string& text, const std::string& source);

// A JSON value as it appears in a message, cut short so a huge array cannot flood it.
std::string show(const Json& v);

// The shortest text that reads back as v.
std::string format_double(double v);

// Text from the input as it appears in a message: invalid UTF-8 bytes written as \xNN, so that
// the message itself is valid UTF-8, and at most `max` characters, so that a huge value cannot
// flood it. `keep_end` keeps the last characters instead of the first.
std::string clip(const std::string& text, std::size_t max = 60, bool keep_end = false);

}  // namespace clshade::json_text
