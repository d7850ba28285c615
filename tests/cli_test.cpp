// The clshade tool end to end: images it writes are read back with OpenImageIO, and every bad
// input gets its exit code, a message that names the problem, and no output file.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "clshade/clshade.hpp"
#include "clshade/demo.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

namespace fs = std::filesystem;

using test::CliRun;

using test::Image;
using test::read_image;

std::string write_file(const test::TempDir& dir, const std::string& name, const std::string& text) {
  std::string path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

// A small G-buffer of the demo geometry, and the default scene as a file.
struct ShadeInputs {
  test::TempDir dir;
  std::string gbuffer, scene;
  GBuffer g;
  ShadeInputs() {
    Scene s = embedded_scene("default");
    g = render_demo_gbuffer(48, 32, s.eye());
    gbuffer = dir.file("g.exr");
    save_gbuffer_exr(gbuffer, g);
    scene = write_file(dir, "scene.json", scene_to_json(s.desc()));
  }
};

TEST(CliRender, WritesAPngOfTheRequestedSizeWithLitSpheresAndABlackSky) {
  test::TempDir dir;
  const std::string out = dir.file("r.png");
  CliRun r = test::run_cli("render --out " + out + " --width 160 --height 120");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("device:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("samples:     19200"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("G sample-lights/s"), std::string::npos) << r.output;
  Image img = read_image(out);
  ASSERT_EQ(img.width, 160);
  ASSERT_EQ(img.height, 120);
  ASSERT_EQ(img.channels, 3);
  // The top-left corner is sky (background: exactly 0); the image centre is a lit sphere.
  for (int c = 0; c < 3; ++c) EXPECT_EQ(img.at(0, 0, c), 0.0f);
  float centre = img.at(80, 60, 0) + img.at(80, 60, 1) + img.at(80, 60, 2);
  EXPECT_GT(centre, 0.3f) << "centre pixel too dark";
  double mean = 0;
  for (float v : img.pixels) mean += v;
  mean /= static_cast<double>(img.pixels.size());
  EXPECT_GT(mean, 0.1);  // a well-exposed image, not a black one
  EXPECT_LT(mean, 0.9);
}

TEST(CliRender, WritesALinearExrWithAovsThatSumToTheBeauty) {
  test::TempDir dir;
  const std::string out = dir.file("r.exr");
  CliRun r = test::run_cli("render --out " + out + " --width 64 --height 48 --aovs");
  ASSERT_EQ(r.code, 0) << r.output;
  Image img = read_image(out);
  ASSERT_EQ(img.channels, 13);  // with the per-pixel light count, `lights`
  std::vector<std::string> want = {
      "R",         "G",         "B",          "ambient.R",  "ambient.G",  "ambient.B", "diffuse.R",
      "diffuse.G", "diffuse.B", "specular.R", "specular.G", "specular.B", "lights"};
  for (const auto& name : want)
    EXPECT_NE(std::find(img.names.begin(), img.names.end(), name), img.names.end()) << name;
  auto index = [&](const std::string& n) {
    return static_cast<int>(std::find(img.names.begin(), img.names.end(), n) - img.names.begin());
  };
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) {
        const char* ch[] = {"R", "G", "B"};
        float beauty = img.at(x, y, index(ch[c]));
        float sum = img.at(x, y, index(std::string("ambient.") + ch[c])) +
                    img.at(x, y, index(std::string("diffuse.") + ch[c])) +
                    img.at(x, y, index(std::string("specular.") + ch[c]));
        ASSERT_TRUE(std::isfinite(beauty));
        // Three float additions: a few ulp of the sum.
        ASSERT_NEAR(beauty, sum, 4e-7f * (1.0f + sum)) << "pixel " << x << "," << y;
      }
}

TEST(CliShade, ShadesAGBufferLikeTheLibraryDoes) {
  ShadeInputs in;
  const std::string out = in.dir.file("s.exr");
  CliRun r = test::run_cli("shade --scene " + in.scene + " --gbuffer " + in.gbuffer + " --out " +
                           out + " --aovs");
  ASSERT_EQ(r.code, 0) << r.output;
  Image img = read_image(out);
  ASSERT_EQ(img.width, 48);
  ASSERT_EQ(img.height, 32);
  ASSERT_EQ(img.channels, 13);  // R, G, B, the three AOVs and `lights`
  ASSERT_EQ(img.names[0], "R");
  // The same shading through the API (same device, same precision, and the tool's automatic
  // origin) gives the same numbers.
  Shader shader(test::context());
  const std::size_t n = in.g.samples.size();
  std::vector<float> rgb(3 * n);
  Outputs o;
  o.rgb = rgb;
  ShadeOptions options;
  options.origin_mode = OriginMode::Auto;
  shader.shade(Scene::from_json_file(in.scene), in.g.samples.view(), o, options);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(img.pixels[i * img.channels + c], rgb[3 * i + c]) << "sample " << i;
}

TEST(CliShade, WritesAnSrgbPng) {
  ShadeInputs in;
  const std::string out = in.dir.file("s.png");
  CliRun r =
      test::run_cli("shade --scene " + in.scene + " --gbuffer " + in.gbuffer + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  Image img = read_image(out);
  EXPECT_EQ(img.width, 48);
  EXPECT_EQ(img.channels, 3);
}

// Bad input: exit code 2, a message naming the problem, and no output file.
void expect_bad_input(const std::string& args, const std::string& out, const std::string& fragment,
                      int code = 2) {
  CliRun r = test::run_cli(args);
  EXPECT_EQ(r.code, code) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << "missing '" << fragment << "' in:\n"
                                                        << r.output;
  if (!out.empty()) EXPECT_FALSE(fs::exists(out)) << out << " was written";
  if (!out.empty()) {
    for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
      EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "leftover " << e.path();
  }
}

TEST(CliBadInput, MalformedSceneJsonNamesFileLineAndColumn) {
  ShadeInputs in;
  std::string bad =
      write_file(in.dir, "bad.json", "{\n  \"eye\": [0, 1, 5],\n  \"ambient\": [0.1 0.1]\n}\n");
  std::string out = in.dir.file("o.exr");
  expect_bad_input("shade --scene " + bad + " --gbuffer " + in.gbuffer + " --out " + out, out,
                   "bad.json:3:");
}

TEST(CliBadInput, InvalidSceneValueNamesTheJsonPath) {
  ShadeInputs in;
  std::string text = scene_to_json(embedded_scene("default").desc());
  auto pos = text.find("\"cutoff\":");
  ASSERT_NE(pos, std::string::npos);
  auto end = text.find_first_of(",}", pos);
  text.replace(pos, end - pos, "\"cutoff\": 120");
  std::string bad = write_file(in.dir, "bad.json", text);
  std::string out = in.dir.file("o.exr");
  expect_bad_input("shade --scene " + bad + " --gbuffer " + in.gbuffer + " --out " + out, out,
                   ".cutoff: 120");
}

// A scene path that never ends (a device, an endless pipe) is bad input, not a read until the
// machine runs out of memory.
TEST(CliBadInput, EndlessSceneFileIsRejectedAtTheSizeLimit) {
  ShadeInputs in;
  std::string out = in.dir.file("o.exr");
  expect_bad_input("shade --scene /dev/zero --gbuffer " + in.gbuffer + " --out " + out, out,
                   "/dev/zero: larger than 256 MiB");
}

TEST(CliBadInput, GBufferMissingChannelsListsTheChannelsItHas) {
  ShadeInputs in;
  std::string rgb_only = in.dir.file("rgb.exr");
  std::vector<float> px(16 * 3, 0.5f);
  write_image(rgb_only, 4, 4, {{"", px.data()}});
  std::string out = in.dir.file("o.exr");
  expect_bad_input("shade --scene " + in.scene + " --gbuffer " + rgb_only + " --out " + out, out,
                   "R, G, B");
}

TEST(CliBadInput, MaterialIndexBeyondTheSceneTable) {
  ShadeInputs in;
  SceneDesc one = embedded_scene("default").desc();
  one.materials.resize(1);
  std::string scene = write_file(in.dir, "one.json", scene_to_json(one));
  std::string out = in.dir.file("o.exr");
  expect_bad_input("shade --scene " + scene + " --gbuffer " + in.gbuffer + " --out " + out, out,
                   "is beyond the scene's 1 materials");
}

TEST(CliBadInput, UnreadableAndUnwritableFiles) {
  ShadeInputs in;
  std::string out = in.dir.file("o.exr");
  expect_bad_input(
      "shade --scene " + in.dir.file("none.json") + " --gbuffer " + in.gbuffer + " --out " + out,
      out, "none.json");
  expect_bad_input(
      "shade --scene " + in.scene + " --gbuffer " + in.dir.file("none.exr") + " --out " + out, out,
      "none.exr");
  std::string nodir = in.dir.file("no/such/dir/o.png");
  expect_bad_input("render --width 8 --height 8 --out " + nodir, "", "no/such/dir/o.png");
  EXPECT_FALSE(fs::exists(nodir));
}

TEST(CliBadInput, UnsupportedOutputFormat) {
  test::TempDir dir;
  std::string out = dir.file("o.jpg");
  expect_bad_input("render --width 8 --height 8 --out " + out, out, "unsupported output format");
}

TEST(CliUsage, BadUsageExitsWithTwo) {
  EXPECT_EQ(test::run_cli("").code, 2);
  EXPECT_EQ(test::run_cli("frobnicate").code, 2);
  expect_bad_input("render --widht 8", "", "unknown option '--widht'");
  expect_bad_input("render --width", "", "--width needs a value");
  expect_bad_input("render --width 0", "", "--width must be an integer");
  expect_bad_input("shade --gbuffer g.exr --out o.exr", "", "--scene is required");
  expect_bad_input("render --precision exact", "", "unknown precision 'exact'");
}

// A command line that cannot mean what it says is refused before any work, and the input it
// names is left as it was.
TEST(CliUsage, RepeatedOptionsAreRefused) {
  test::TempDir dir;
  const std::string a = dir.file("a.png"), b = dir.file("b.png");
  expect_bad_input("render --width 8 --height 8 --out " + a + " --out " + b, a,
                   "--out is given twice");
  EXPECT_FALSE(fs::exists(b));
  expect_bad_input("render --width 8 --height 8 --aovs --aovs --out " + dir.file("a.exr"),
                   dir.file("a.exr"), "--aovs is given twice");
}

TEST(CliUsage, AovsWithAPngOutputAreRefused) {
  ShadeInputs in;
  const std::string out = in.dir.file("o.png");
  expect_bad_input(
      "shade --scene " + in.scene + " --gbuffer " + in.gbuffer + " --out " + out + " --aovs", out,
      "--aovs needs an EXR output");
  expect_bad_input("render --width 8 --height 8 --aovs --out " + out, out,
                   "--aovs needs an EXR output");
}

TEST(CliUsage, AnOutputOverAnInputOrAnotherOutputIsRefused) {
  ShadeInputs in;
  const auto before = fs::file_size(in.gbuffer);
  expect_bad_input(
      "shade --scene " + in.scene + " --gbuffer " + in.gbuffer + " --out " + in.gbuffer, "",
      "--gbuffer and --out name the same file");
  // The same file by another name: through a link, and through "..".
  const std::string link = in.dir.file("link.exr");
  fs::create_symlink(in.gbuffer, link);
  expect_bad_input("shade --scene " + in.scene + " --gbuffer " + link + " --out " + in.gbuffer, "",
                   "--gbuffer and --out name the same file");
  fs::create_directory(in.dir.file("sub"));
  expect_bad_input("shade --scene " + in.scene + " --gbuffer " + in.gbuffer + " --out " +
                       in.dir.file("sub/../g.exr"),
                   "", "--gbuffer and --out name the same file");
  EXPECT_EQ(fs::file_size(in.gbuffer), before);
  EXPECT_NO_THROW(load_gbuffer_exr(in.gbuffer));
  const std::string png = in.dir.file("r.png");
  expect_bad_input("render --width 8 --height 8 --out " + png + " --light-heatmap " + png, png,
                   "--out and --light-heatmap name the same file");
}

TEST(CliUsage, HelpOnEverySubcommand) {
  for (std::string cmd : {"render", "shade", "devices"}) {
    CliRun r = test::run_cli(cmd + " --help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.output.find("usage: clshade " + cmd), std::string::npos) << r.output;
  }
  CliRun r = test::run_cli("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("render"), std::string::npos);
}

TEST(CliDevices, ListsDevicesAndMarksTheDefault) {
  CliRun r = test::run_cli("devices");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("platform 0:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  * "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("default: "), std::string::npos) << r.output;
}

TEST(CliDevices, UnknownDeviceIsARuntimeFailureThatListsTheDevices) {
  test::TempDir dir;
  std::string out = dir.file("o.png");
  expect_bad_input("render --width 8 --height 8 --device no-such-device --out " + out, out,
                   "no OpenCL device matches 'no-such-device'", 1);
  CliRun r = test::run_cli("render --width 8 --height 8 --out " + out, "CLSHADE_DEVICE=9:9");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("CLSHADE_DEVICE"), std::string::npos) << r.output;
}

TEST(CliDevices, NoOpenClPlatformSaysHowToInstallPocl) {
  // An empty vendor directory makes the ICD loader find no platform at all.
  test::TempDir dir;
  CliRun r = test::run_cli("devices",
                           "OCL_ICD_VENDORS=" + dir.path() + " OPENCL_VENDOR_PATH=" + dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("pocl-opencl-icd"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace clshade
