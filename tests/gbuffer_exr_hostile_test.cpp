// The OpenEXR G-buffer loader against hostile files: truncated at every byte, headers declaring
// huge images, tiles or attributes, wrong channel types, zero sizes, other formats under an .exr
// name. Each must give a clear InputError or load in bounded memory; none may crash or hang.
// The files are written byte by byte here, so that every header field can be set to anything;
// the inputs that the fuzzer (fuzz/gbuffer_exr_fuzzer.cpp) found problems with are here too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"

namespace fs = std::filesystem;

namespace {

enum PixelType : std::int32_t { kUint = 0, kHalf = 1, kFloat = 2 };

void put32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void put64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void put_float(std::string& out, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  put32(out, u);
}

// Half-float bit patterns of the few values the tests use.
std::uint16_t half_bits(float v) {
  if (v == 0.0f) return 0x0000;
  if (v == 0.25f) return 0x3400;
  if (v == 0.5f) return 0x3800;
  if (v == 1.0f) return 0x3C00;
  if (v == 2.0f) return 0x4000;
  if (v == -1.0f) return 0xBC00;
  ADD_FAILURE() << "no half pattern for " << v;
  return 0;
}

// An uncompressed scanline OpenEXR file, written field by field.
struct Exr {
  int x0 = 0, y0 = 0;
  int width = 2, height = 2;
  std::vector<std::pair<std::string, PixelType>> channels = {{"N.X", kFloat}, {"N.Y", kFloat},
                                                             {"N.Z", kFloat}, {"P.X", kFloat},
                                                             {"P.Y", kFloat}, {"P.Z", kFloat}};
  std::vector<std::string> extra_attributes;  // already encoded
  std::uint32_t version = 2;

  // The value of a channel at a pixel: distinct, and exact in half precision.
  static float value(const std::string& channel, int i) {
    const float base[] = {0.0f, 0.25f, 0.5f, 1.0f, 2.0f, -1.0f};
    return base[(i + static_cast<int>(channel.back()) + static_cast<int>(channel[0])) % 6];
  }

  static std::string attribute(const std::string& name, const std::string& type,
                               const std::string& value) {
    std::string a = name + '\0' + type + '\0';
    put32(a, static_cast<std::uint32_t>(value.size()));
    return a + value;
  }

  std::string header() const {
    std::string out = "\x76\x2f\x31\x01";
    put32(out, version);
    std::vector<std::pair<std::string, PixelType>> sorted = channels;
    std::sort(sorted.begin(), sorted.end());
    std::string chlist;
    for (const auto& [name, type] : sorted) {
      chlist += name + '\0';
      put32(chlist, static_cast<std::uint32_t>(type));
      chlist += std::string(4, '\0');  // pLinear, reserved
      put32(chlist, 1);                // x sampling
      put32(chlist, 1);                // y sampling
    }
    chlist += '\0';
    out += attribute("channels", "chlist", chlist);
    out += attribute("compression", "compression", std::string(1, '\0'));
    std::string window;
    // In 64 bits: the corners of a hostile window need not fit an int.
    for (std::int64_t v : {std::int64_t{x0}, std::int64_t{y0}, std::int64_t{x0} + width - 1,
                           std::int64_t{y0} + height - 1}) {
      put32(window, static_cast<std::uint32_t>(v));
    }
    out += attribute("dataWindow", "box2i", window);
    out += attribute("displayWindow", "box2i", window);
    out += attribute("lineOrder", "lineOrder", std::string(1, '\0'));
    std::string one;
    put_float(one, 1.0f);
    out += attribute("pixelAspectRatio", "float", one);
    std::string centre;
    put_float(centre, 0.0f);
    put_float(centre, 0.0f);
    out += attribute("screenWindowCenter", "v2f", centre);
    out += attribute("screenWindowWidth", "float", one);
    for (const std::string& a : extra_attributes) out += a;
    return out + '\0';
  }

  std::string bytes() const {
    std::string out = header();
    std::vector<std::pair<std::string, PixelType>> sorted = channels;
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::string> chunks;
    for (int y = 0; y < height; ++y) {
      std::string data;
      for (const auto& [name, type] : sorted) {
        for (int x = 0; x < width; ++x) {
          const float v = value(name, y * width + x);
          if (type == kHalf) {
            const std::uint16_t h = half_bits(v);
            data += static_cast<char>(h & 0xFF);
            data += static_cast<char>(h >> 8);
          } else if (type == kUint) {
            put32(data, static_cast<std::uint32_t>(std::max(v, 0.0f) * 4));
          } else {
            put_float(data, v);
          }
        }
      }
      std::string chunk;
      put32(chunk, static_cast<std::uint32_t>(y0 + y));
      put32(chunk, static_cast<std::uint32_t>(data.size()));
      chunks.push_back(chunk + data);
    }
    std::uint64_t offset = out.size() + 8 * chunks.size();
    for (const std::string& c : chunks) {
      put64(out, offset);
      offset += c.size();
    }
    for (const std::string& c : chunks) out += c;
    return out;
  }
};

class GBufferExrHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("clshade-gbuffer-hostile-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& bytes, const std::string& name = "g.exr") const {
    const std::string file = (dir_ / name).string();
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
  }

  // The InputError message of loading these bytes, or a marker the test prints.
  std::string load_error(const std::string& bytes) const {
    const std::string file = write(bytes);
    try {
      clshade::load_gbuffer_exr(file);
    } catch (const clshade::InputError& e) {
      const std::string message = e.what();
      if (message.find(file) == std::string::npos) return "<message lacks the path: " + message;
      return message;
    } catch (const std::exception& e) {
      return std::string("<threw a non-InputError: ") + e.what() + ">";
    }
    return "<did not throw>";
  }

  fs::path dir_;
};

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

// The header with one attribute's 4-byte size field replaced.
std::string with_attribute_size(std::string bytes, const std::string& name, std::int32_t size) {
  const std::size_t at = bytes.find(name + '\0');
  if (at == std::string::npos) return bytes;
  const std::size_t type_end = bytes.find('\0', at + name.size() + 1);
  std::memcpy(&bytes[type_end + 1], &size, sizeof size);
  return bytes;
}

TEST_F(GBufferExrHostile, TheHandWrittenFileLoads) {
  const Exr exr;
  const clshade::GBuffer g = clshade::load_gbuffer_exr(write(exr.bytes()));
  ASSERT_EQ(g.width, 2);
  ASSERT_EQ(g.height, 2);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(g.samples.px[i], Exr::value("P.X", i));
    EXPECT_EQ(g.samples.nz[i], Exr::value("N.Z", i));
  }
}

// --- Truncation ------------------------------------------------------------------------------

TEST_F(GBufferExrHostile, EveryTruncationIsAnInputError) {
  const std::string whole = Exr{}.bytes();
  for (std::size_t n = 0; n < whole.size(); ++n) {
    const std::string message = load_error(whole.substr(0, n));
    ASSERT_NE(message[0], '<') << "cut at " << n << ": " << message;
  }
}

TEST_F(GBufferExrHostile, EveryTruncationOfALibraryWrittenFileIsAnInputError) {
  clshade::GBuffer g;
  g.width = 4;
  g.height = 4;
  g.samples.resize(16);
  g.samples.material.assign(16, 1);
  g.samples.mask.assign(16, 1);
  const std::string whole_file = (dir_ / "whole.exr").string();
  clshade::save_gbuffer_exr(whole_file, g);
  std::ifstream in(whole_file, std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t n = 0; n < whole.size(); n += 7) {
    const std::string message = load_error(whole.substr(0, n));
    ASSERT_NE(message[0], '<') << "cut at " << n << ": " << message;
  }
}

TEST_F(GBufferExrHostile, EmptyAndMagicOnlyFiles) {
  EXPECT_TRUE(Contains(load_error(""), "not an OpenEXR file"));
  EXPECT_TRUE(Contains(load_error("\x76\x2f\x31\x01"), "not an OpenEXR file"));
  EXPECT_TRUE(Contains(load_error(std::string("\x76\x2f\x31\x01\x02\0\0\0", 8)),
                       "the header is truncated"));
}

// --- Huge declarations -----------------------------------------------------------------------

TEST_F(GBufferExrHostile, MillionByMillionIsRejectedBeforeAllocating) {
  Exr exr;
  exr.width = 1000000;
  exr.height = 1000000;
  EXPECT_TRUE(Contains(load_error(exr.header()), "1000000x1000000 is more than 2^31 samples"));
}

TEST_F(GBufferExrHostile, FullIntRangeWindowIsRejected) {
  Exr exr;
  exr.x0 = std::numeric_limits<int>::min();
  exr.width = 0;  // x1 = x0 - 1 + 0 wraps to INT_MAX below
  std::string bytes = exr.header();
  const std::string key = std::string("dataWindow") + '\0' + "box2i" + '\0';
  const std::size_t box = bytes.find(key) + key.size() + 4;
  const std::int32_t window[4] = {std::numeric_limits<int>::min(), 0,
                                  std::numeric_limits<int>::max(), 1};
  std::memcpy(&bytes[box], window, sizeof window);
  EXPECT_TRUE(Contains(load_error(bytes), "4294967296x2 is more than 2^31 samples"));
}

// Under 2^31 samples, but far more pixels than a small file can hold.
TEST_F(GBufferExrHostile, LargeImageInATinyFileIsRejected) {
  Exr exr;
  exr.width = 40000;
  exr.height = 40000;
  const std::string message = load_error(exr.header() + std::string(400000, '\0'));
  EXPECT_TRUE(Contains(message, "its header declares 40000x40000 with 6 channels")) << message;
  EXPECT_TRUE(Contains(message, "the file is truncated or its header is damaged")) << message;
}

TEST_F(GBufferExrHostile, OneEnormousRowIsRejected) {
  Exr exr;
  exr.width = 2000000000;
  exr.height = 1;
  EXPECT_TRUE(Contains(load_error(exr.header() + std::string(64, '\0')),
                       "its header declares 2000000000x1"));
}

// Few enough bytes decoded to pass the check above, but one offset table entry per row.
TEST_F(GBufferExrHostile, MoreChunksThanTheFileCanIndexAreRejected) {
  Exr exr;
  exr.channels = {{"P.X", kHalf}};
  exr.width = 1;
  exr.height = 8000000;
  const std::string message = load_error(exr.header());
  EXPECT_TRUE(Contains(message, "its header declares 8000000 chunks")) << message;
}

TEST_F(GBufferExrHostile, HugeTilesAreRejected) {
  Exr exr;
  exr.version = 2 | 0x200;
  std::string tiles;
  put32(tiles, 0x7fffffff);
  put32(tiles, 0x7fffffff);
  tiles += '\0';
  exr.extra_attributes.push_back(Exr::attribute("tiles", "tiledesc", tiles));
  EXPECT_TRUE(Contains(load_error(exr.header() + std::string(64, '\0')),
                       "its header declares 2x2 with 6 channels"));
}

// Found by the fuzzer: OpenEXR allocated a string attribute's declared size before reading it.
TEST_F(GBufferExrHostile, AttributeLargerThanTheFileIsRejected) {
  Exr exr;
  exr.extra_attributes.push_back(Exr::attribute("capDate", "string", "2024:01:01 00:00:00"));
  const std::string message = load_error(with_attribute_size(exr.bytes(), "capDate", 1835355412));
  EXPECT_TRUE(Contains(message, "header attribute 'capDate' declares 1835355412 bytes")) << message;
}

// Found by the fuzzer: OpenEXR reads a channel list up to its empty name, not its declared size,
// and a fixed-size attribute by its type, so a wrong size put the file's real attributes out of
// step with the ones checked here; the next "attribute" OpenEXR read then declared 1.7 GB.
TEST_F(GBufferExrHostile, ChannelListRunningPastItsSizeIsRejected) {
  const std::string bytes = Exr{}.bytes();
  const std::size_t at = bytes.find(std::string("channels") + '\0' + "chlist" + '\0') + 16;
  std::int32_t size;
  std::memcpy(&size, &bytes[at], sizeof size);
  EXPECT_TRUE(Contains(load_error(with_attribute_size(bytes, "channels", size - 1)),
                       "the channel list runs past its declared size"));
  EXPECT_TRUE(Contains(load_error(with_attribute_size(bytes, "channels", size + 1)),
                       "the channel list ends before its declared size"));
}

TEST_F(GBufferExrHostile, FixedSizeAttributeWithAnotherSizeIsRejected) {
  const std::string message = load_error(with_attribute_size(Exr{}.bytes(), "dataWindow", 18));
  EXPECT_TRUE(Contains(message,
                       "header attribute 'dataWindow' of type box2i declares 18 bytes "
                       "instead of 16"))
      << message;
}

TEST_F(GBufferExrHostile, StringVectorWithAHugeStringIsRejected) {
  Exr exr;
  std::string value;
  put32(value, 3);
  value += "abc";
  put32(value, 0x7ffffff0);
  value += "x";
  exr.extra_attributes.push_back(Exr::attribute("names", "stringvector", value));
  EXPECT_TRUE(Contains(load_error(exr.bytes()), "a string vector holds a string of 2147483632"));
}

TEST_F(GBufferExrHostile, PreviewLargerThanItsAttributeIsRejected) {
  Exr exr;
  std::string value;
  put32(value, 100000);
  put32(value, 100000);
  value += std::string(16, '\0');
  exr.extra_attributes.push_back(Exr::attribute("preview", "preview", value));
  EXPECT_TRUE(Contains(load_error(exr.bytes()), "a preview image of 100000x100000 pixels"));
}

TEST_F(GBufferExrHostile, NegativeAttributeSizeIsRejected) {
  const std::string message = load_error(with_attribute_size(Exr{}.bytes(), "lineOrder", -5));
  EXPECT_TRUE(Contains(message, "header attribute 'lineOrder' declares -5 bytes")) << message;
}

TEST_F(GBufferExrHostile, OverlongAttributeNameIsRejected) {
  std::string bytes = Exr{}.header();
  bytes.insert(8, std::string(300, 'a'));
  EXPECT_TRUE(Contains(load_error(bytes), "a name longer than 255 characters"));
}

// --- Channel types ---------------------------------------------------------------------------

TEST_F(GBufferExrHostile, HalfChannelsAreConvertedToFloat) {
  Exr exr;
  for (auto& [name, type] : exr.channels) type = kHalf;
  const clshade::GBuffer g = clshade::load_gbuffer_exr(write(exr.bytes()));
  ASSERT_EQ(g.samples.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(g.samples.px[i], Exr::value("P.X", i)) << i;
    EXPECT_EQ(g.samples.py[i], Exr::value("P.Y", i)) << i;
    EXPECT_EQ(g.samples.ny[i], Exr::value("N.Y", i)) << i;
  }
}

TEST_F(GBufferExrHostile, MixedHalfAndFloatChannelsAreConverted) {
  Exr exr;
  exr.channels = {{"N.X", kHalf},  {"N.Y", kFloat}, {"N.Z", kHalf},
                  {"P.X", kFloat}, {"P.Y", kHalf},  {"P.Z", kFloat}};
  const clshade::GBuffer g = clshade::load_gbuffer_exr(write(exr.bytes()));
  ASSERT_EQ(g.samples.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(g.samples.nx[i], Exr::value("N.X", i));
    EXPECT_EQ(g.samples.py[i], Exr::value("P.Y", i));
  }
}

// OpenImageIO would scale uint values into [0, 1]: positions 1, 2, 3 would load as 2.3e-10,
// 4.7e-10, 7e-10 without a word.
TEST_F(GBufferExrHostile, UnsignedPositionsOrNormalsAreRejected) {
  Exr exr;
  exr.channels = {{"N.X", kFloat}, {"N.Y", kFloat}, {"N.Z", kUint},
                  {"P.X", kFloat}, {"P.Y", kFloat}, {"P.Z", kFloat}};
  const std::string message = load_error(exr.bytes());
  EXPECT_TRUE(Contains(message,
                       "channel 'N.Z' holds uint values; positions and normals must be "
                       "half or float"))
      << message;
}

TEST_F(GBufferExrHostile, StringAttributesNamedLikeChannelsAreNotChannels) {
  Exr exr;
  exr.channels = {{"B", kHalf}, {"G", kHalf}, {"R", kHalf}};
  for (const char* name : {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"}) {
    exr.extra_attributes.push_back(Exr::attribute(name, "string", "0.5"));
  }
  const std::string message = load_error(exr.bytes());
  EXPECT_TRUE(Contains(message, "lacks channel(s) P.X, P.Y, P.Z, N.X, N.Y, N.Z")) << message;
  EXPECT_TRUE(Contains(message, "it has: R, G, B")) << message;
}

TEST_F(GBufferExrHostile, UnknownPixelTypeIsRejected) {
  std::string bytes = Exr{}.bytes();
  const std::size_t at = bytes.find(std::string("P.X") + '\0') + 4;
  bytes[at] = 7;
  EXPECT_TRUE(Contains(load_error(bytes), "cannot read G-buffer"));
}

TEST_F(GBufferExrHostile, NoChannelsAtAll) {
  Exr exr;
  exr.channels.clear();
  EXPECT_TRUE(Contains(load_error(exr.bytes()), "cannot read G-buffer"));
}

// --- Sizes and formats -----------------------------------------------------------------------

TEST_F(GBufferExrHostile, ZeroAndNegativeSizesAreRejected) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{0, 2}, {2, 0}, {0, 0}, {-5, 2}}) {
    Exr exr;
    exr.width = w;
    exr.height = h;
    EXPECT_TRUE(Contains(load_error(exr.header() + std::string(64, '\0')), "cannot read G-buffer"))
        << w << "x" << h;
  }
}

TEST_F(GBufferExrHostile, DeepFilesAreRejected) {
  Exr exr;
  exr.version = 2 | 0x800;
  EXPECT_TRUE(Contains(load_error(exr.bytes()), "deep EXR files are not supported"));
}

TEST_F(GBufferExrHostile, PngRenamedToExrIsRejected) {
  const std::string png = (dir_ / "image.png").string();
  std::vector<float> rgb(3 * 4, 0.5f);
  clshade::write_image(png, 2, 2, {{"", rgb.data()}});
  std::ifstream in(png, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(Contains(load_error(bytes), "not an OpenEXR file"));
}

TEST_F(GBufferExrHostile, DirectoryAndMissingFile) {
  const std::string missing = (dir_ / "absent.exr").string();
  EXPECT_THROW(clshade::load_gbuffer_exr(missing), clshade::InputError);
  EXPECT_THROW(clshade::load_gbuffer_exr(dir_.string()), clshade::InputError);
}

TEST_F(GBufferExrHostile, RandomBytesAfterAValidMagic) {
  std::mt19937 rng(12345);
  for (int i = 0; i < 200; ++i) {
    std::string bytes = "\x76\x2f\x31\x01";
    const int n = static_cast<int>(rng() % 512);
    for (int k = 0; k < n; ++k) bytes += static_cast<char>(rng());
    ASSERT_TRUE(Contains(load_error(bytes), "cannot read G-buffer")) << "input " << i;
  }
}

}  // namespace
