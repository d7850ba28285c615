// The clshade tool's light culling end to end: --cull-threshold, the EXR `lights` channel,
// render --light-heatmap and the embedded many-lights scene. Images are read back with
// OpenImageIO and compared with the demo G-buffer's mask.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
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

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The mask of the demo G-buffer `clshade render` shades for `scene` at this size.
std::vector<std::uint8_t> demo_mask(const std::string& scene, int width, int height) {
  return render_demo_gbuffer(width, height, embedded_scene(scene).eye()).samples.mask;
}

// The largest shininess or spot exponent: the p of the precision bounds (docs/NUMERICS.md).
double bound_exponent(const Scene& scene) {
  double p = 0.0;
  for (const Material& m : scene.materials()) p = std::max(p, static_cast<double>(m.shininess));
  for (const Light& l : scene.lights()) {
    if (l.type == LightType::Spot) p = std::max(p, static_cast<double>(l.exponent));
  }
  return p;
}

std::string render_args(const std::string& scene, int width, int height, const std::string& out) {
  return "render --scene " + scene + " --width " + std::to_string(width) + " --height " +
         std::to_string(height) + " --out " + out;
}

TEST(CliCull, BadThresholdIsAUsageErrorNamingTheFlag) {
  test::TempDir dir;
  const std::string out = dir.file("o.exr");
  for (const char* value : {"-1", "-1e-30", "nan", "inf", "1e999", "abc", "0x", ""}) {
    const std::string flag = std::string("--cull-threshold='") + value + "'";
    for (const std::string& command :
         {"render --width 8 --height 8 --out " + out + " " + flag,
          "shade --scene s.json --gbuffer g.exr --out " + out + " " + flag}) {
      CliRun r = test::run_cli(command);
      EXPECT_EQ(r.code, 2) << command << "\n" << r.output;
      EXPECT_TRUE(contains(r.output, "--cull-threshold must be a finite number >= 0"))
          << command << "\n"
          << r.output;
    }
  }
  CliRun r = test::run_cli("render --width 8 --height 8 --out " + out + " --cull-threshold");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--cull-threshold needs a value")) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliCull, HeatmapMustBeAPng) {
  test::TempDir dir;
  const std::string out = dir.file("o.png");
  for (const char* name : {"heat.exr", "heat.jpg", "heat"}) {
    CliRun r =
        test::run_cli(render_args("default", 8, 8, out) + " --light-heatmap " + dir.file(name));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "--light-heatmap")) << r.output;
    EXPECT_TRUE(contains(r.output, "unsupported output format")) << r.output;
  }
  EXPECT_TRUE(dir.entries().empty()) << "something was written";
}

TEST(CliCull, EmbeddedSceneNamesListManyLights) {
  const std::vector<std::string> names = embedded_scene_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "many-lights"), names.end());
  const Scene scene = embedded_scene("many-lights");
  EXPECT_GE(scene.lights().size(), 1024u);
  for (std::size_t i = 0; i < scene.lights().size(); ++i) {
    const Light& l = scene.lights()[i];
    ASSERT_NE(l.type, LightType::Directional) << "light " << i;
    ASSERT_GT(l.range, 0.0f) << "light " << i;
    ASSERT_TRUE(std::isfinite(l.range)) << "light " << i;
  }
  // The demo G-buffer's material indices refer to the default scene's table.
  auto materials_json = [](const Scene& s) {
    SceneDesc only_materials;
    only_materials.materials = s.desc().materials;
    return scene_to_json(only_materials);
  };
  EXPECT_EQ(materials_json(scene), materials_json(embedded_scene("default")));
}

TEST(CliCull, ManyLightsHeatmapAndLightsChannel) {
  test::TempDir dir;
  const int w = 64, h = 48;
  const std::string out = dir.file("r.exr"), heat = dir.file("heat.png");
  CliRun r = test::run_cli(render_args("many-lights", w, h, out) +
                           " --cull-threshold 0 --light-heatmap " + heat);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* line : {"culling:     threshold 0, ", " tiles", "evaluated per sample",
                           "cull bound:", "cull time:", "all lights:", "heat map:", "min ", "mean ",
                           "max ", "wrote:       " /* both files */}) {
    EXPECT_TRUE(contains(r.output, line)) << "missing '" << line << "' in:\n" << r.output;
  }
  EXPECT_TRUE(contains(r.output, "wrote:       " + heat)) << r.output;

  const std::vector<std::uint8_t> mask = demo_mask("many-lights", w, h);
  const auto light_count = static_cast<float>(embedded_scene("many-lights").lights().size());
  Image img = read_image(out);
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  const int lights = img.channel("lights");
  ASSERT_GE(lights, 0) << "no 'lights' channel";
  std::size_t geometry = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const float v = img.at(i, lights);
    ASSERT_EQ(v, std::floor(v)) << "pixel " << i << " has a fractional count";
    if (mask[i] == 0) {
      ASSERT_EQ(v, 0.0f) << "background pixel " << i;
    } else {
      ++geometry;
      ASSERT_GE(v, 1.0f) << "pixel " << i;
      ASSERT_LE(v, light_count) << "pixel " << i;
    }
  }
  ASSERT_GT(geometry, 0u);

  Image map = read_image(heat);
  ASSERT_EQ(map.width, w);
  ASSERT_EQ(map.height, h);
  ASSERT_EQ(map.channels, 3);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const float sum = map.at(i, 0) + map.at(i, 1) + map.at(i, 2);
    if (mask[i] == 0) {
      ASSERT_EQ(sum, 0.0f) << "background pixel " << i << " is not black";
    } else {
      // The ramp's darkest colour is clear of the background's black.
      ASSERT_GT(sum, 0.05f) << "geometry pixel " << i;
    }
  }
}

TEST(CliCull, ThresholdZeroWithoutRangesIsTheUnculledImage) {
  test::TempDir dir;
  const int w = 64, h = 48;
  const std::string plain = dir.file("plain.exr"), culled = dir.file("culled.exr");
  CliRun r0 = test::run_cli(render_args("default", w, h, plain));
  ASSERT_EQ(r0.code, 0) << r0.output;
  EXPECT_FALSE(contains(r0.output, "culling:")) << r0.output;
  CliRun r1 = test::run_cli(render_args("default", w, h, culled) + " --cull-threshold 0");
  ASSERT_EQ(r1.code, 0) << r1.output;

  const std::vector<std::uint8_t> mask = demo_mask("default", w, h);
  const auto light_count = static_cast<float>(embedded_scene("default").lights().size());
  Image a = read_image(plain), b = read_image(culled);
  ASSERT_EQ(a.channels, 3);  // no --aovs, no --cull-threshold: no lights channel
  const int lights = b.channel("lights");
  ASSERT_GE(lights, 0) << "no 'lights' channel";
  for (std::size_t i = 0; i < mask.size(); ++i) {
    ASSERT_EQ(b.at(i, lights), mask[i] ? light_count : 0.0f) << "pixel " << i;
    for (const char* c : {"R", "G", "B"}) {
      ASSERT_EQ(a.at(i, a.channel(c)), b.at(i, b.channel(c))) << c << " of pixel " << i;
    }
  }

  // clshade shade takes the flag too, with the G-buffer's width as the image width.
  const Scene scene = embedded_scene("default");
  const GBuffer g = render_demo_gbuffer(w, h, scene.eye());
  const std::string gbuffer = dir.file("g.exr"), scene_file = dir.file("scene.json");
  save_gbuffer_exr(gbuffer, g);
  std::ofstream(scene_file) << scene_to_json(scene.desc());
  const std::string shaded = dir.file("shaded.exr");
  CliRun r2 = test::run_cli("shade --scene " + scene_file + " --gbuffer " + gbuffer + " --out " +
                            shaded + " --cull-threshold 0");
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_TRUE(contains(r2.output, "all lights:")) << r2.output;
  Image s = read_image(shaded);
  const int shaded_lights = s.channel("lights");
  ASSERT_GE(shaded_lights, 0) << "no 'lights' channel";
  for (std::size_t i = 0; i < mask.size(); ++i) {
    ASSERT_EQ(s.at(i, shaded_lights), mask[i] ? light_count : 0.0f) << "pixel " << i;
  }
}

TEST(CliCull, ManyLightsAtZeroCullsMostLightsWithinThePreciseBound) {
  test::TempDir dir;
  // Large enough for dozens of screen tiles, so each tile's list is local.
  const int w = 160, h = 120;
  const std::string plain = dir.file("plain.exr"), culled = dir.file("culled.exr");
  CliRun r0 = test::run_cli(render_args("many-lights", w, h, plain) + " --aovs");
  ASSERT_EQ(r0.code, 0) << r0.output;
  CliRun r1 = test::run_cli(render_args("many-lights", w, h, culled) + " --cull-threshold 0");
  ASSERT_EQ(r1.code, 0) << r1.output;

  const Scene scene = embedded_scene("many-lights");
  const std::size_t light_count = scene.lights().size();
  const std::vector<std::uint8_t> mask = demo_mask("many-lights", w, h);
  Image a = read_image(plain), b = read_image(culled);
  const int lights_a = a.channel("lights"), lights_b = b.channel("lights");
  ASSERT_GE(lights_a, 0) << "no 'lights' channel with --aovs";
  ASSERT_GE(lights_b, 0) << "no 'lights' channel with --cull-threshold";

  // T = 0 leaves out only lights beyond their range, whose window is exactly 0, so the two runs
  // may differ only by the precise mode's rounding (docs/NUMERICS.md):
  // 64 * 2^-23 * (1 + p) * |ref| + 2^-24 per channel, |ref| the larger of the two values.
  const double p = bound_exponent(scene);
  double sum_culled = 0.0;
  std::size_t geometry = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] == 0) continue;
    ++geometry;
    ASSERT_EQ(a.at(i, lights_a), static_cast<float>(light_count)) << "pixel " << i;
    sum_culled += b.at(i, lights_b);
    for (const char* c : {"R", "G", "B"}) {
      const double va = a.at(i, a.channel(c)), vb = b.at(i, b.channel(c));
      const double ref = std::max(std::fabs(va), std::fabs(vb));
      const double bound = 64.0 * std::ldexp(1.0, -23) * (1.0 + p) * ref + std::ldexp(1.0, -24);
      ASSERT_LE(std::fabs(va - vb), bound)
          << c << " of pixel " << i << ": unculled " << va << ", culled " << vb;
    }
  }
  ASSERT_GT(geometry, 0u);
  const double mean = sum_culled / static_cast<double>(geometry);
  EXPECT_LT(mean, 0.25 * static_cast<double>(light_count))
      << "culling kept " << mean << " of " << light_count << " lights per pixel";
  EXPECT_TRUE(
      contains(r1.output, "evaluated per sample on average, of " + std::to_string(light_count)))
      << r1.output;
}

}  // namespace
}  // namespace clshade
