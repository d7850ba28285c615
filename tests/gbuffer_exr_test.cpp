// load_gbuffer_exr and save_gbuffer_exr: channel names (ours and Blender's), optional material
// and mask, and the errors for missing channels, bad material values and broken files.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

class GBufferExrTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return dir_.file(name); }
  std::vector<std::string> entries() const { return dir_.entries(); }

  clshade::test::TempDir dir_;
};

// The value written to channel c of pixel i by write_exr, distinct for every (i, c).
float channel_value(int i, int c) { return static_cast<float>(c * 100 + i) + 0.25f; }

// Writes a float EXR with the given channels; `fill` returns the value of (pixel, channel).
template <typename Fill>
void write_exr(const std::string& file, int w, int h, const std::vector<std::string>& names,
               Fill fill) {
  OIIO::ImageSpec spec(w, h, static_cast<int>(names.size()), OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  std::vector<float> data(static_cast<std::size_t>(w) * h * names.size());
  for (int i = 0; i < w * h; ++i) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      data[i * names.size() + c] = fill(i, names[c]);
    }
  }
  auto out = OIIO::ImageOutput::create(file);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(file, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, data.data())) << out->geterror();
  ASSERT_TRUE(out->close()) << out->geterror();
}

std::string load_error(const std::string& file) {
  try {
    clshade::load_gbuffer_exr(file);
  } catch (const clshade::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError loading " << file;
  return {};
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

clshade::GBuffer sample_gbuffer(int w, int h) {
  clshade::GBuffer g;
  g.width = w;
  g.height = h;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  auto& s = g.samples;
  for (auto* plane : {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz}) plane->resize(n);
  s.material.resize(n);
  s.mask.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.px[i] = 0.5f * i - 3.0f;
    s.py[i] = 1e-20f * i;
    s.pz[i] = -12345.678f + i;
    s.nx[i] = std::sin(static_cast<float>(i));
    s.ny[i] = std::cos(static_cast<float>(i));
    s.nz[i] = 0.0f;
    s.material[i] = static_cast<std::uint32_t>(i * 7);
    s.mask[i] = (i % 3) != 0;
  }
  return g;
}

TEST_F(GBufferExrTest, LoadsPositionsNormalsMaterialAndMask) {
  const int w = 4, h = 3;
  const std::string file = path("g.exr");
  write_exr(file, w, h, {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "material", "A"},
            [](int i, const std::string& name) {
              if (name == "material") return static_cast<float>(i % 5);
              if (name == "A") return i % 2 ? 0.0f : 0.5f;
              const int c = std::string("P.XP.YP.ZN.XN.YN.Z").find(name) / 3;
              return channel_value(i, c);
            });
  const clshade::GBuffer g = clshade::load_gbuffer_exr(file);
  ASSERT_EQ(g.width, w);
  ASSERT_EQ(g.height, h);
  const auto& s = g.samples;
  ASSERT_EQ(s.size(), 12u);
  ASSERT_EQ(s.material.size(), 12u);
  ASSERT_EQ(s.mask.size(), 12u);
  const std::vector<float>* planes[] = {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz};
  for (int c = 0; c < 6; ++c) {
    ASSERT_EQ(planes[c]->size(), 12u);
    for (int i = 0; i < w * h; ++i)
      EXPECT_EQ((*planes[c])[i], channel_value(i, c)) << c << " " << i;
  }
  for (int i = 0; i < w * h; ++i) {
    EXPECT_EQ(s.material[i], static_cast<std::uint32_t>(i % 5)) << i;
    EXPECT_EQ(s.mask[i], i % 2 ? 0 : 1) << i;
  }
}

TEST_F(GBufferExrTest, OptionalChannelsMayBeAbsent) {
  const std::string file = path("plain.exr");
  write_exr(file, 2, 2, {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"},
            [](int i, const std::string&) { return static_cast<float>(i); });
  const clshade::GBuffer g = clshade::load_gbuffer_exr(file);
  EXPECT_EQ(g.samples.size(), 4u);
  EXPECT_TRUE(g.samples.material.empty());
  EXPECT_TRUE(g.samples.mask.empty());
}

TEST_F(GBufferExrTest, LoadsBlenderMultilayerNamesFromTheFirstCompleteLayer) {
  const std::string file = path("blender.exr");
  // "Aaa" sorts first but has no normals; "Bview" and "Cview" are both complete.
  std::vector<std::string> names = {"Aaa.Position.X",   "Aaa.Position.Y",   "Aaa.Position.Z",
                                    "Bview.Combined.R", "Bview.Combined.G", "Bview.Combined.B",
                                    "Bview.Combined.A", "Bview.Depth.Z"};
  for (const char* layer : {"Bview", "Cview"}) {
    for (const char* pass : {"Position", "Normal"}) {
      for (const char* axis : {"X", "Y", "Z"}) {
        names.push_back(std::string(layer) + "." + pass + "." + axis);
      }
    }
  }
  write_exr(file, 3, 2, names, [](int i, const std::string& name) {
    if (name == "Bview.Combined.A") return i == 4 ? 0.0f : 1.0f;
    float base = name[0] == 'B' ? 1000.0f : name[0] == 'C' ? 2000.0f : 3000.0f;
    if (contains(name, "Normal")) base += 100.0f;
    const char axis = name.back();
    return base + (axis == 'Y' ? 10.0f : axis == 'Z' ? 20.0f : 0.0f) + i;
  });
  const clshade::GBuffer g = clshade::load_gbuffer_exr(file);
  ASSERT_EQ(g.samples.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(g.samples.px[i], 1000.0f + i);
    EXPECT_EQ(g.samples.py[i], 1010.0f + i);
    EXPECT_EQ(g.samples.pz[i], 1020.0f + i);
    EXPECT_EQ(g.samples.nx[i], 1100.0f + i);
    EXPECT_EQ(g.samples.ny[i], 1110.0f + i);
    EXPECT_EQ(g.samples.nz[i], 1120.0f + i);
  }
  // The combined pass's alpha marks Blender's transparent background.
  ASSERT_EQ(g.samples.mask.size(), 6u);
  EXPECT_EQ(g.samples.mask[4], 0);
  EXPECT_EQ(g.samples.mask[3], 1);
}

TEST_F(GBufferExrTest, LoadsUnsignedIntegerMaterialChannel) {
  const std::string file = path("uint.exr");
  OIIO::ImageSpec spec(2, 1, 7, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "material"};
  spec.channelformats.assign(6, OIIO::TypeDesc::FLOAT);
  spec.channelformats.push_back(OIIO::TypeDesc::UINT32);
  std::uint32_t words[14] = {};
  words[6] = 4000000000u;  // beyond float's exact integers
  words[13] = 3;
  auto out = OIIO::ImageOutput::create(file);
  ASSERT_TRUE(out && out->open(file, spec)) << OIIO::geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UNKNOWN, words)) << out->geterror();
  ASSERT_TRUE(out->close());
  const clshade::GBuffer g = clshade::load_gbuffer_exr(file);
  ASSERT_EQ(g.samples.material.size(), 2u);
  EXPECT_EQ(g.samples.material[0], 4000000000u);
  EXPECT_EQ(g.samples.material[1], 3u);
}

TEST_F(GBufferExrTest, MissingChannelsErrorNamesFileAndListsChannelsPresent) {
  const std::string file = path("beauty.exr");
  write_exr(file, 2, 2, {"R", "G", "B", "P.X", "P.Y", "P.Z"},
            [](int, const std::string&) { return 0.0f; });
  const std::string message = load_error(file);
  EXPECT_TRUE(contains(message, file)) << message;
  EXPECT_TRUE(contains(message, "N.X")) << message;
  for (const char* present : {"R, ", "G, ", "B", "P.Y"}) {
    EXPECT_TRUE(contains(message, present)) << present << " missing from: " << message;
  }
}

TEST_F(GBufferExrTest, RejectsNonIntegerNegativeAndNonFiniteMaterial) {
  const float bad_values[] = {1.5f, -1.0f, std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity()};
  const char* spelled[] = {"1.5", "-1", "nan", "inf"};
  for (int k = 0; k < 4; ++k) {
    const std::string file = path("bad" + std::to_string(k) + ".exr");
    const float bad = bad_values[k];
    // Pixel (2, 1) of a 3x2 image is sample 5.
    write_exr(file, 3, 2, {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "material"},
              [bad](int i, const std::string& name) {
                return name == "material" && i == 5 ? bad : 1.0f;
              });
    const std::string message = load_error(file);
    EXPECT_TRUE(contains(message, file)) << message;
    EXPECT_TRUE(contains(message, "(2, 1)")) << message;
    EXPECT_TRUE(contains(message, spelled[k])) << message;
  }
}

TEST_F(GBufferExrTest, NonFinitePositionsAndNormalsAreKept) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::string file = path("nonfinite.exr");
  write_exr(file, 2, 1, {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"},
            [&](int i, const std::string& name) {
              if (i == 0 && name == "P.Y") return nan;
              if (i == 1 && name == "N.Z") return -inf;
              return 1.0f;
            });
  const clshade::GBuffer g = clshade::load_gbuffer_exr(file);
  EXPECT_TRUE(std::isnan(g.samples.py[0]));
  EXPECT_EQ(g.samples.nz[1], -inf);
  EXPECT_EQ(g.samples.px[0], 1.0f);
}

TEST_F(GBufferExrTest, SaveThenLoadIsExact) {
  clshade::GBuffer g = sample_gbuffer(5, 4);
  g.samples.material[3] = (1u << 24) + 1;  // would round in a float channel
  g.samples.px[2] = std::numeric_limits<float>::infinity();
  const std::string file = path("round.exr");
  clshade::save_gbuffer_exr(file, g);
  EXPECT_EQ(entries(), std::vector<std::string>{"round.exr"});

  const clshade::GBuffer back = clshade::load_gbuffer_exr(file);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 4);
  const auto& a = g.samples;
  const auto& b = back.samples;
  EXPECT_EQ(b.px, a.px);
  EXPECT_EQ(b.py, a.py);
  EXPECT_EQ(b.pz, a.pz);
  EXPECT_EQ(b.nx, a.nx);
  EXPECT_EQ(b.ny, a.ny);
  EXPECT_EQ(b.nz, a.nz);
  EXPECT_EQ(b.material, a.material);
  EXPECT_EQ(b.mask, a.mask);
}

TEST_F(GBufferExrTest, SaveWritesOnlyThePresentOptionalChannels) {
  clshade::GBuffer g = sample_gbuffer(3, 3);
  g.samples.material.clear();
  g.samples.mask.clear();
  const std::string file = path("bare.exr");
  clshade::save_gbuffer_exr(file, g);
  auto in = OIIO::ImageInput::open(file);
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().nchannels, 6);
  EXPECT_LT(in->spec().channelindex("material"), 0);
  EXPECT_LT(in->spec().channelindex("A"), 0);
  in.reset();
  const clshade::GBuffer back = clshade::load_gbuffer_exr(file);
  EXPECT_TRUE(back.samples.material.empty());
  EXPECT_TRUE(back.samples.mask.empty());
  EXPECT_EQ(back.samples.nx, g.samples.nx);
}

TEST_F(GBufferExrTest, SaveRejectsMismatchedArraysAndLeavesNoFile) {
  clshade::GBuffer g = sample_gbuffer(3, 3);
  g.samples.mask.resize(4);
  EXPECT_THROW(clshade::save_gbuffer_exr(path("bad.exr"), g), clshade::InputError);
  g = sample_gbuffer(3, 3);
  g.height = 4;
  EXPECT_THROW(clshade::save_gbuffer_exr(path("bad.exr"), g), clshade::InputError);
  EXPECT_TRUE(entries().empty());
}

TEST_F(GBufferExrTest, SaveToUnwritableDirectoryThrowsAndLeavesNoFile) {
  const std::string file = path("missing/g.exr");
  try {
    clshade::save_gbuffer_exr(file, sample_gbuffer(2, 2));
    FAIL() << "expected InputError";
  } catch (const clshade::InputError& e) {
    EXPECT_TRUE(contains(e.what(), file)) << e.what();
  }
  EXPECT_TRUE(entries().empty());
}

TEST_F(GBufferExrTest, TruncatedFileThrowsInputError) {
  const std::string whole = path("whole.exr");
  clshade::save_gbuffer_exr(whole, sample_gbuffer(64, 64));
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  const std::string cut = path("cut.exr");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string message = load_error(cut);
  EXPECT_TRUE(contains(message, cut)) << message;
}

TEST_F(GBufferExrTest, NonExrFilesThrowInputError) {
  const std::string text = path("notes.exr");
  std::ofstream(text) << "this is not an image\n";
  EXPECT_TRUE(contains(load_error(text), text));

  // A real image of another format, whatever its name says.
  const std::string png = path("image.png");
  std::vector<float> rgb(3 * 4, 0.5f);
  clshade::write_image(png, 2, 2, {{"", rgb.data()}});
  const std::string disguised = path("disguised.exr");
  fs::rename(png, disguised);
  const std::string message = load_error(disguised);
  EXPECT_TRUE(contains(message, disguised)) << message;

  EXPECT_TRUE(contains(load_error(path("absent.exr")), path("absent.exr")));
}

TEST_F(GBufferExrTest, AbsurdDimensionsAreRejectedBeforeAllocating) {
  const std::string small = path("small.exr");
  clshade::save_gbuffer_exr(small, sample_gbuffer(2, 2));
  std::ifstream in(small, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Rewrite the header's dataWindow (box2i: xMin, yMin, xMax, yMax) to 100000 x 100000.
  const std::string key = std::string("dataWindow") + '\0' + "box2i" + '\0';
  const std::size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::size_t box = at + key.size() + 4;
  const std::int32_t window[4] = {0, 0, 99999, 99999};
  std::memcpy(&bytes[box], window, sizeof(window));
  // Room for the longer chunk offset table, so OpenEXR accepts the header.
  bytes.append(200000, '\0');
  const std::string huge = path("huge.exr");
  std::ofstream(huge, std::ios::binary) << bytes;
  const std::string message = load_error(huge);
  EXPECT_TRUE(contains(message, huge)) << message;
  EXPECT_TRUE(contains(message, "100000x100000 is more than 2^31 samples")) << message;
}

}  // namespace
