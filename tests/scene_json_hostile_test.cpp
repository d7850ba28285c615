// The JSON scene loader against hostile input: deep nesting, huge values, a million lights,
// extreme numbers, bad encodings, trailing bytes. Each must give a clear InputError or load in
// bounded time and memory; none may crash, hang or throw anything else. The inputs that the
// fuzzer (fuzz/scene_json_fuzzer.cpp) found problems with are here too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "clshade/errors.hpp"
#include "clshade/scene.hpp"

namespace clshade {
namespace {

// The message of the InputError that loading `text` throws, or a marker the test prints.
std::string load_error(const std::string& text) {
  try {
    Scene::from_json_string(text, "hostile.json");
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<threw a non-InputError: ") + e.what() + ">";
  }
  return "<did not throw>";
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "\"" << text.substr(0, 500) << "\" does not contain \"" << part << "\"";
}

// Messages quote the input; however big the input, a message stays readable.
::testing::AssertionResult Short(const std::string& message) {
  if (message.size() < 400) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "a " << message.size() << "-byte message starting \"" << message.substr(0, 200) << "\"";
}

// Well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF);
// messages must be printable as UTF-8 even when the input is not.
bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::uint32_t cp = 0;
    std::size_t len = 0;
    if (c < 0x80) {
      cp = c, len = 1;
    } else if ((c >> 5) == 0x6) {
      cp = c & 0x1F, len = 2;
    } else if ((c >> 4) == 0xE) {
      cp = c & 0x0F, len = 3;
    } else if ((c >> 3) == 0x1E) {
      cp = c & 0x07, len = 4;
    } else {
      return false;
    }
    if (i + len > s.size()) return false;
    for (std::size_t k = 1; k < len; ++k) {
      const unsigned char b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xC0) != 0x80) return false;
      cp = cp << 6 | (b & 0x3F);
    }
    const std::uint32_t min[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

const std::string kMaterials =
    R"("materials": [{"name": "m", "diffuse": [1, 1, 1], "shininess": 1}])";
const std::string kValid = R"({"eye": [0, 0, 5], )" + kMaterials + R"(, "lights": []})";

std::string scene_with_eye(const std::string& eye) {
  return R"({"eye": )" + eye + ", " + kMaterials + R"(, "lights": []})";
}

std::string scene_with_lights(std::size_t n) {
  const std::string light = R"({"type": "point", "position": [1, 2, 3], "color": [1, 1, 1]})";
  std::string text = R"({"eye": [0, 0, 5], )" + kMaterials + R"(, "lights": [)";
  text.reserve(text.size() + n * (light.size() + 1) + 2);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) text += ',';
    text += light;
  }
  return text + "]}";
}

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// --- Nesting ---------------------------------------------------------------------------------

TEST(SceneJsonHostileNesting, MillionOpenArraysAreRejected) {
  const std::string message = load_error(std::string(1000000, '['));
  EXPECT_TRUE(Contains(message, "hostile.json:1:65: JSON nested deeper than 64 levels"));
}

TEST(SceneJsonHostileNesting, HundredThousandClosedObjectsAreRejected) {
  std::string text;
  for (int i = 0; i < 100000; ++i) text += R"({"a":)";
  text += "1";
  text += std::string(100000, '}');
  EXPECT_TRUE(Contains(load_error(text), "JSON nested deeper than 64 levels"));
}

TEST(SceneJsonHostileNesting, MillionLevelsInsideALightAreRejected) {
  const std::string text = R"({"eye": [0, 0, 5], )" + kMaterials + R"(, "lights": [)" +
                           std::string(1000000, '[') + std::string(1000000, ']') + "]}";
  EXPECT_TRUE(Contains(load_error(text), "JSON nested deeper than 64 levels"));
}

TEST(SceneJsonHostileNesting, EscapedQuotesDoNotHideBrackets) {
  // If \" ended the string, the brackets after it would be counted as nesting.
  const std::string text = R"({"eye": [0, 0, 5], "materials": [{"name": "\"[[[[\\", )"
                           R"("diffuse": [1, 1, 1], "shininess": 1}], "lights": []})";
  EXPECT_NO_THROW(Scene::from_json_string(text));
}

// --- Size ------------------------------------------------------------------------------------

TEST(SceneJsonHostileSize, FiftyMegabyteNameLoads) {
  const std::string name(50u << 20, 'n');
  const std::string text = R"({"eye": [0, 0, 5], "materials": [{"name": ")" + name +
                           R"(", "diffuse": [1, 1, 1], "shininess": 1}], "lights": []})";
  const Scene scene = Scene::from_json_string(text);
  EXPECT_EQ(scene.materials()[0].name.size(), name.size());
}

// Files are read up to 256 MiB (a scene at the light limit is a few tens of MiB). A regular
// file over it is rejected from its size; a device that never ends, once the limit is read.
std::string file_error(const std::string& path) {
  try {
    Scene::from_json_file(path);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<threw a non-InputError: ") + e.what() + ">";
  }
  return "<did not throw>";
}

TEST(SceneJsonHostileSize, FileOverTheLimitIsRejectedWithItsPath) {
  const std::string path = ::testing::TempDir() + "clshade_hostile_over_limit.json";
  {
    std::ofstream f(path, std::ios::binary);
    f << "{";
  }
  // Sparse: one byte more than the limit costs no disk.
  std::filesystem::resize_file(path, (std::uintmax_t{256} << 20) + 1);
  const std::string message = file_error(path);
  std::filesystem::remove(path);
  EXPECT_EQ(message, path + ": larger than 256 MiB, the limit for a scene file");
}

TEST(SceneJsonHostileSize, EndlessDeviceIsRejectedAtTheLimit) {
  EXPECT_EQ(file_error("/dev/zero"), "/dev/zero: larger than 256 MiB, the limit for a scene file");
}

TEST(SceneJsonHostileSize, HugeStringWhereAVectorIsExpectedGivesAShortMessage) {
  const std::string message = load_error(scene_with_eye('"' + std::string(8u << 20, 'x') + '"'));
  EXPECT_TRUE(Contains(message, "hostile.json: eye: expected an array of 3 numbers, got \"xxx"));
  EXPECT_TRUE(Short(message));
}

TEST(SceneJsonHostileSize, FiftyMegabyteUnterminatedStringGivesAShortMessage) {
  const std::string message = load_error(R"({"eye": ")" + std::string(50u << 20, 'x'));
  EXPECT_TRUE(Contains(message, "missing closing quote")) << message;
  EXPECT_TRUE(Contains(message, "last read: '...xxxx"));
  EXPECT_TRUE(Short(message));
}

TEST(SceneJsonHostileSize, ClippedTailOfFourByteCharactersIsMarkedAndValidUtf8) {
  std::string emoji;
  for (int i = 0; i < 1000; ++i) emoji += "\xF0\x9F\x98\x80";
  const std::string message = load_error(R"({"eye": ")" + emoji);
  EXPECT_TRUE(Contains(message, "last read: '...\xF0\x9F\x98\x80"));
  EXPECT_TRUE(valid_utf8(message)) << message;
  EXPECT_TRUE(Short(message));
}

TEST(SceneJsonHostileSize, MillionElementArrayWhereAVectorIsExpected) {
  std::string array = "[0";
  for (int i = 1; i < 1000000; ++i) array += ",0";
  array += "]";
  const std::string message = load_error(scene_with_eye(array));
  EXPECT_TRUE(Contains(message, "hostile.json: eye: expected an array of 3 numbers, got [0,0,"));
  EXPECT_TRUE(Short(message));
}

TEST(SceneJsonHostileSize, MegabyteKeysGiveShortMessages) {
  const std::string key(1u << 20, 'k');
  const std::string unknown = load_error(R"({")" + key + R"(": 1})");
  EXPECT_TRUE(Contains(unknown, "hostile.json: kkkk"));
  EXPECT_TRUE(Contains(unknown, "...: unknown key"));
  EXPECT_TRUE(Short(unknown));
  const std::string duplicate = load_error(R"({")" + key + R"(": 1, ")" + key + R"(": 2})");
  EXPECT_TRUE(Contains(duplicate, "...: duplicate key"));
  EXPECT_TRUE(Short(duplicate));
}

TEST(SceneJsonHostileSize, MegabyteNumberGivesAShortMessage) {
  const std::string message =
      load_error(scene_with_eye("[0, 0, 1" + std::string(1u << 20, '0') + "]"));
  EXPECT_TRUE(Contains(message, "hostile.json: eye[2]: number overflow parsing '1000"));
  EXPECT_TRUE(Short(message));
}

// --- Lights ----------------------------------------------------------------------------------

TEST(SceneJsonHostileLights, TheLimitLoads) {
  const Scene scene = Scene::from_json_string(scene_with_lights(65536));
  EXPECT_EQ(scene.lights().size(), 65536u);
}

TEST(SceneJsonHostileLights, OneMoreThanTheLimitIsRejected) {
  EXPECT_EQ(load_error(scene_with_lights(65537)),
            "hostile.json: lights: more than 65536 lights (the limit)");
}

// Rejected as soon as the parser reaches light 65537, before the rest are built.
TEST(SceneJsonHostileLights, MillionLightsAreRejectedQuickly) {
  EXPECT_TRUE(Contains(load_error(scene_with_lights(1000000)), "more than 65536 lights"));
}

TEST(SceneJsonHostileLights, MillionNonObjectsInTheLightsArrayAreRejected) {
  std::string lights = "[0";
  for (int i = 1; i < 1000000; ++i) lights += ",0";
  const std::string text =
      R"({"eye": [0, 0, 5], )" + kMaterials + R"(, "lights": )" + lights + "]}";
  EXPECT_TRUE(Contains(load_error(text), "more than 65536 lights"));
}

TEST(SceneJsonHostileLights, ScenesBuiltInCodeHaveTheSameLimit) {
  SceneDesc desc;
  desc.materials.resize(1);
  desc.lights.resize(65537);
  try {
    Scene scene(desc);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "scene: lights: 65537 lights is more than 65536 (the limit)");
  }
  desc.lights.resize(65536);
  EXPECT_NO_THROW(Scene scene(desc));
}

// --- Numbers ---------------------------------------------------------------------------------

TEST(SceneJsonHostileNumbers, OverflowingDoublesAreRejectedWithThePath) {
  EXPECT_EQ(load_error(scene_with_eye("[0, 0, 1e400]")),
            "hostile.json: eye[2]: number overflow parsing '1e400'");
  EXPECT_EQ(load_error(scene_with_eye("[-1e400, 0, 0]")),
            "hostile.json: eye[0]: number overflow parsing '-1e400'");
}

TEST(SceneJsonHostileNumbers, UnderflowingDoublesBecomeZero) {
  const Scene scene = Scene::from_json_string(scene_with_eye("[1e-400, -1e-400, 4.9e-324]"));
  EXPECT_EQ(scene.eye()[0], 0.0f);
  EXPECT_EQ(scene.eye()[1], 0.0f);
  EXPECT_EQ(scene.eye()[2], 0.0f);
}

TEST(SceneJsonHostileNumbers, NegativeZeroKeepsItsSignOnlyAsAFloatLiteral) {
  const Scene scene = Scene::from_json_string(scene_with_eye("[-0, -0.0, -0e0]"));
  EXPECT_EQ(bits(scene.eye()[0]), bits(0.0f));  // "-0" is the integer 0
  EXPECT_EQ(bits(scene.eye()[1]), bits(-0.0f));
  EXPECT_EQ(bits(scene.eye()[2]), bits(-0.0f));
}

TEST(SceneJsonHostileNumbers, HugeIntegersAreRangeChecked) {
  EXPECT_TRUE(Contains(load_error(scene_with_eye("[0, 0, 1" + std::string(40, '0') + "]")),
                       "eye[2]: 1e+40 is outside the float32 range"));
  const Scene scene = Scene::from_json_string(scene_with_eye(
      "[18446744073709551615, -9223372036854775808, 123456789012345678901234567890]"));
  EXPECT_EQ(scene.eye()[0], 18446744073709551615.0f);
  EXPECT_EQ(scene.eye()[1], -9223372036854775808.0f);
  EXPECT_EQ(scene.eye()[2], 123456789012345678901234567890.0f);
}

TEST(SceneJsonHostileNumbers, NanAndInfinityLiteralsAreMalformed) {
  for (const char* literal :
       {"NaN", "nan", "-NaN", "Infinity", "-Infinity", "inf", "1e", "01", ".5", "+1", "0x10"}) {
    const std::string message = load_error(scene_with_eye(std::string("[0, 0, ") + literal + "]"));
    EXPECT_TRUE(Contains(message, "hostile.json:1:")) << literal;
    EXPECT_TRUE(Contains(message, "malformed JSON")) << literal;
  }
}

// --- Encoding --------------------------------------------------------------------------------

TEST(SceneJsonHostileEncoding, InvalidUtf8IsMalformedAndTheMessageIsValidUtf8) {
  for (const std::string bad :
       {"\xff", "\xc0\xaf", "\xed\xa0\x80", "\xe2\x82", "\xf4\x90\x80\x80"}) {
    const std::string in_value =
        load_error(R"({"eye": [0, 0, 5], "materials": [{"name": ")" + bad +
                   R"(", "diffuse": [1, 1, 1], "shininess": 1}], "lights": []})");
    EXPECT_TRUE(Contains(in_value, "hostile.json:1:")) << in_value;
    EXPECT_TRUE(Contains(in_value, "ill-formed UTF-8")) << in_value;
    EXPECT_TRUE(valid_utf8(in_value)) << in_value;
    const std::string in_key = load_error("{\"" + bad + "\": 1}");
    EXPECT_TRUE(Contains(in_key, "ill-formed UTF-8")) << in_key;
    EXPECT_TRUE(valid_utf8(in_key)) << in_key;
    const std::string outside = load_error(kValid.substr(0, 10) + bad + kValid.substr(10));
    EXPECT_TRUE(Contains(outside, "malformed JSON")) << outside;
    EXPECT_TRUE(valid_utf8(outside)) << outside;
  }
  EXPECT_TRUE(Contains(load_error(scene_with_eye("[0, 0, 5]").insert(2, "\xff")), "\\xFF"));
}

TEST(SceneJsonHostileEncoding, LoneSurrogateEscapesAreMalformed) {
  for (const char* escape : {"\\ud800", "\\udc00", "\\ud800\\u0041"}) {
    const std::string message =
        load_error(R"({"eye": [0, 0, 5], "materials": [{"name": ")" + std::string(escape) +
                   R"(", "diffuse": [1, 1, 1], "shininess": 1}], "lights": []})");
    EXPECT_TRUE(Contains(message, "surrogate")) << escape;
  }
}

TEST(SceneJsonHostileEncoding, Utf8ByteOrderMarkIsSkippedAndNotCountedAsAColumn) {
  const std::string bom = "\xEF\xBB\xBF";
  EXPECT_NO_THROW(Scene::from_json_string(bom + kValid));
  EXPECT_TRUE(Contains(load_error(bom + "{\"eye\": x}"), "hostile.json:1:9: malformed JSON"));
  // Only at the very start; UTF-16 marks are not UTF-8.
  EXPECT_TRUE(Contains(load_error(" " + bom + kValid), "malformed JSON"));
  EXPECT_TRUE(Contains(load_error("\xFF\xFE" + kValid), "malformed JSON"));
  EXPECT_TRUE(Contains(load_error(bom + bom + kValid), "malformed JSON"));
}

TEST(SceneJsonHostileEncoding, EscapedNulInANameIsKept) {
  const Scene scene = Scene::from_json_string(
      R"({"eye": [0, 0, 5], "materials": [{"name": "a\u0000b", "diffuse": [1, 1, 1], )"
      R"("shininess": 1}], "lights": []})");
  EXPECT_EQ(scene.materials()[0].name, std::string("a\0b", 3));
}

TEST(SceneJsonHostileEncoding, RawControlCharactersInStringsAreMalformed) {
  const std::string message = load_error(R"({"eye": [0, 0, 5], "materials": [{"name": "a)" +
                                         std::string(1, '\x01') + R"(b"}]})");
  EXPECT_TRUE(Contains(message, "hostile.json:1:")) << message;
  EXPECT_TRUE(Contains(message, "control character U+0001 (SOH) must be escaped")) << message;
}

// --- Trailing bytes --------------------------------------------------------------------------

TEST(SceneJsonHostileTrailing, GarbageAfterTheSceneIsMalformed) {
  EXPECT_TRUE(Contains(load_error(kValid + " x"), "expected end of input"));
  EXPECT_TRUE(Contains(load_error(kValid + kValid), "expected end of input"));
  EXPECT_TRUE(Contains(load_error(kValid + ","), "expected end of input"));
  EXPECT_NO_THROW(Scene::from_json_string(kValid + " \n\t\r\n"));
}

// nlohmann's lexer takes a NUL byte for the end of the input, so "{...}\0junk" used to load.
TEST(SceneJsonHostileTrailing, NulBytesAreMalformedWherever) {
  const std::string nul(1, '\0');
  EXPECT_EQ(load_error(kValid + nul),
            "hostile.json:1:" + std::to_string(kValid.size() + 1) + ": malformed JSON: NUL byte");
  EXPECT_TRUE(Contains(load_error(kValid + nul + "garbage"), "malformed JSON: NUL byte"));
  EXPECT_TRUE(Contains(load_error(nul + kValid), "hostile.json:1:1: malformed JSON: NUL byte"));
  // Inside a string, even after a backslash.
  EXPECT_TRUE(Contains(load_error(R"({"eye": "a\)" + nul + R"("})"), "malformed JSON: NUL byte"));
}

TEST(SceneJsonHostileTrailing, EmptyAndWhitespaceOnlyInputsAreMalformed) {
  for (const std::string text : {"", " ", "\n\n", "\xEF\xBB\xBF"}) {
    EXPECT_TRUE(Contains(load_error(text), "malformed JSON")) << text.size();
  }
}

}  // namespace
}  // namespace clshade
