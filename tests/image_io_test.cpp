// write_image and srgb_encode_8bit: what lands on disk, and that failures leave nothing behind.
#include "clshade/image_io.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

class ImageIoTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return dir_.file(name); }
  std::vector<std::string> entries() const { return dir_.entries(); }

  clshade::test::TempDir dir_;
};

std::vector<float> ramp(int width, int height, float scale, float offset) {
  std::vector<float> v(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = offset + scale * static_cast<float>(i);
  return v;
}

// Reads one named channel as float, or fails the test.
std::vector<float> read_channel(const std::string& file, const std::string& name) {
  auto in = OIIO::ImageInput::open(file);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const int c = in->spec().channelindex(name);
  EXPECT_GE(c, 0) << "no channel " << name;
  if (c < 0) return {};
  std::vector<float> v(static_cast<std::size_t>(in->spec().width) * in->spec().height);
  EXPECT_TRUE(in->read_image(0, 0, c, c + 1, OIIO::TypeDesc::FLOAT, v.data())) << in->geterror();
  return v;
}

TEST(SrgbEncode8Bit, KnownPoints) {
  EXPECT_EQ(clshade::srgb_encode_8bit(0.0f), 0);
  EXPECT_EQ(clshade::srgb_encode_8bit(1.0f), 255);
  EXPECT_EQ(clshade::srgb_encode_8bit(0.5f), 188);
  EXPECT_EQ(clshade::srgb_encode_8bit(0.18f), 118);
  EXPECT_EQ(clshade::srgb_encode_8bit(0.05f), 63);
}

TEST(SrgbEncode8Bit, LinearSegmentBelowThreshold) {
  // 12.92 * x * 255: 0.001 -> 3.29, 0.002 -> 6.59, 0.003 -> 9.88.
  EXPECT_EQ(clshade::srgb_encode_8bit(0.001f), 3);
  EXPECT_EQ(clshade::srgb_encode_8bit(0.002f), 7);
  EXPECT_EQ(clshade::srgb_encode_8bit(0.003f), 10);
  // The two pieces meet at the threshold: 12.92 * 0.0031308 * 255 = 10.31.
  EXPECT_EQ(clshade::srgb_encode_8bit(0.0031308f), 10);
}

TEST(SrgbEncode8Bit, ClampsOutOfRangeAndNonFinite) {
  EXPECT_EQ(clshade::srgb_encode_8bit(-0.5f), 0);
  EXPECT_EQ(clshade::srgb_encode_8bit(1.5f), 255);
  EXPECT_EQ(clshade::srgb_encode_8bit(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(clshade::srgb_encode_8bit(std::numeric_limits<float>::infinity()), 255);
  EXPECT_EQ(clshade::srgb_encode_8bit(-std::numeric_limits<float>::infinity()), 0);
}

TEST(SrgbEncode8Bit, MatchesTheCurveEverywhere) {
  int previous = 0;
  for (int k = 0; k <= 4096; ++k) {
    const double x = k / 4096.0;
    const double e = x < 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    const int code = clshade::srgb_encode_8bit(static_cast<float>(x));
    EXPECT_NEAR(code, e * 255.0, 0.5 + 1e-6) << "x = " << x;
    EXPECT_GE(code, previous) << "not monotonic at x = " << x;
    previous = code;
  }
}

TEST_F(ImageIoTest, ExrRoundTripIsExactForEveryLayer) {
  const int w = 7, h = 5;
  // HDR, negative and tiny values must all survive unchanged in float32.
  std::vector<float> beauty = ramp(w, h, 0.37f, -2.5f);
  beauty[4] = 1e-30f;
  beauty[5] = 65504.5f;
  const std::vector<float> ambient = ramp(w, h, 1.0f / 3.0f, 0.1f);
  const std::vector<float> specular = ramp(w, h, -0.01f, 0.0f);
  const std::string file = path("layers.exr");
  clshade::write_image(
      file, w, h,
      {{"", beauty.data()}, {"ambient", ambient.data()}, {"specular", specular.data()}});

  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_STREQ(in->format_name(), "openexr");
  EXPECT_EQ(in->spec().width, w);
  EXPECT_EQ(in->spec().height, h);
  EXPECT_EQ(in->spec().nchannels, 9);
  in.reset();

  const std::pair<std::string, const std::vector<float>*> layers[] = {
      {"", &beauty}, {"ambient.", &ambient}, {"specular.", &specular}};
  const char* components[] = {"R", "G", "B"};
  for (const auto& [prefix, data] : layers) {
    for (int c = 0; c < 3; ++c) {
      const std::string name = prefix + components[c];
      const std::vector<float> got = read_channel(file, name);
      ASSERT_EQ(got.size(), static_cast<std::size_t>(w * h)) << name;
      for (int i = 0; i < w * h; ++i) {
        ASSERT_EQ(got[i], (*data)[i * 3 + c]) << name << " at sample " << i;
      }
    }
  }
}

TEST_F(ImageIoTest, ExrSingleChannelLayerKeepsItsNameAndValues) {
  const int w = 6, h = 3;
  const std::vector<float> beauty = ramp(w, h, 0.1f, 0.0f);
  std::vector<float> counts(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < counts.size(); ++i) counts[i] = static_cast<float>(i * 7 % 11);
  counts[2] = 16777216.0f;  // 2^24: the largest count float holds exactly
  const std::string file = path("counts.exr");
  clshade::write_image(file, w, h, {{"", beauty.data()}, {"lights", counts.data(), 1}});

  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in) << OIIO::geterror();
  ASSERT_EQ(in->spec().nchannels, 4);
  EXPECT_EQ(in->spec().channelindex("lights.R"), -1);
  in.reset();
  const std::vector<float> got = read_channel(file, "lights");
  ASSERT_EQ(got.size(), counts.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], counts[i]) << "at sample " << i;
  const std::vector<float> green = read_channel(file, "G");
  for (int i = 0; i < w * h; ++i) ASSERT_EQ(green[i], beauty[i * 3 + 1]) << "at sample " << i;
}

TEST_F(ImageIoTest, PngOfASingleChannelFirstLayerIsGrey) {
  const std::vector<float> v = {0.0f, 0.18f, 0.5f, 1.0f};
  const std::string file = path("grey.png");
  clshade::write_image(file, 2, 2, {{"level", v.data(), 1}});
  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in) << OIIO::geterror();
  ASSERT_EQ(in->spec().nchannels, 3);
  std::vector<unsigned char> codes(12);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, codes.data())) << in->geterror();
  for (std::size_t i = 0; i < codes.size(); ++i) {
    ASSERT_EQ(codes[i], clshade::srgb_encode_8bit(v[i / 3])) << "at code " << i;
  }
}

TEST_F(ImageIoTest, RejectsBadChannelCountsUnnamedSingleChannelsAndCollidingNames) {
  std::vector<float> rgb(3 * 4, 0.5f);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {{"x", rgb.data(), 2}}),
               clshade::InputError);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {{"", rgb.data(), 1}}),
               clshade::InputError);
  // A single channel named like one of an RGB layer's channels.
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {{"", rgb.data()}, {"G", rgb.data(), 1}}),
               clshade::InputError);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2,
                                    {{"diffuse", rgb.data()}, {"diffuse.B", rgb.data(), 1}}),
               clshade::InputError);
  EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, PngHoldsSrgbCodesOfTheFirstLayer) {
  const int w = 9, h = 4;
  std::vector<float> beauty = ramp(w, h, 1.0f / 90.0f, -0.1f);  // spans below 0 to above 1
  beauty[7] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> other(beauty.size(), 0.75f);
  const std::string file = path("beauty.png");
  clshade::write_image(file, w, h, {{"", beauty.data()}, {"diffuse", other.data()}});

  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_STREQ(in->format_name(), "png");
  ASSERT_EQ(in->spec().width, w);
  ASSERT_EQ(in->spec().height, h);
  ASSERT_EQ(in->spec().nchannels, 3);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
  std::vector<unsigned char> codes(beauty.size());
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, codes.data())) << in->geterror();
  for (std::size_t i = 0; i < codes.size(); ++i) {
    ASSERT_EQ(codes[i], clshade::srgb_encode_8bit(beauty[i])) << "at value " << i;
  }
}

TEST_F(ImageIoTest, SuccessfulWriteReplacesTargetAndLeavesNoTemporary) {
  const std::string file = path("out.exr");
  std::ofstream(file) << "old contents";
  std::vector<float> rgb = ramp(2, 2, 0.25f, 0.0f);
  clshade::write_image(file, 2, 2, {{"", rgb.data()}});
  EXPECT_EQ(entries(), std::vector<std::string>{"out.exr"});
  EXPECT_EQ(read_channel(file, "G")[3], rgb[3 * 3 + 1]);
}

TEST_F(ImageIoTest, UnwritableDirectoryThrowsAndLeavesNoFile) {
  std::vector<float> rgb(3 * 4, 0.5f);
  const std::string missing_dir = path("no-such-dir/out.png");
  try {
    clshade::write_image(missing_dir, 2, 2, {{"", rgb.data()}});
    FAIL() << "expected InputError";
  } catch (const clshade::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir), std::string::npos) << e.what();
  }
  // A regular file where a directory should be.
  std::ofstream(path("plain-file")) << "x";
  EXPECT_THROW(clshade::write_image(path("plain-file/out.exr"), 2, 2, {{"", rgb.data()}}),
               clshade::InputError);
  EXPECT_EQ(entries(), std::vector<std::string>{"plain-file"});
}

TEST_F(ImageIoTest, FailedRenameRemovesTheTemporary) {
  // The image is written fine, but it cannot replace a non-empty directory.
  fs::create_directories(path("busy.exr/inside"));
  std::vector<float> rgb(3 * 4, 0.5f);
  EXPECT_THROW(clshade::write_image(path("busy.exr"), 2, 2, {{"", rgb.data()}}),
               clshade::InputError);
  EXPECT_EQ(entries(), std::vector<std::string>{"busy.exr"});
  EXPECT_TRUE(fs::is_directory(path("busy.exr/inside")));
}

TEST_F(ImageIoTest, UnsupportedExtensionThrowsAndLeavesNoFile) {
  std::vector<float> rgb(3 * 4, 0.5f);
  for (const char* name : {"out.jpg", "out.tif", "out", "out.exr.txt"}) {
    try {
      clshade::write_image(path(name), 2, 2, {{"", rgb.data()}});
      ADD_FAILURE() << "expected InputError for " << name;
    } catch (const clshade::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path(name)), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, UpperCaseExtensionIsAccepted) {
  std::vector<float> rgb(3 * 4, 0.5f);
  clshade::write_image(path("OUT.PNG"), 2, 2, {{"", rgb.data()}});
  auto in = OIIO::ImageInput::open(path("OUT.PNG"));
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_STREQ(in->format_name(), "png");
}

TEST_F(ImageIoTest, RejectsEmptySizeMissingDataAndDuplicateLayers) {
  std::vector<float> rgb(3 * 4, 0.5f);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 0, 2, {{"", rgb.data()}}), clshade::InputError);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {}), clshade::InputError);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {{"", nullptr}}), clshade::InputError);
  EXPECT_THROW(clshade::write_image(path("a.exr"), 2, 2, {{"x", rgb.data()}, {"x", rgb.data()}}),
               clshade::InputError);
  EXPECT_TRUE(entries().empty());
}

}  // namespace
