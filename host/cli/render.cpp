#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>

#include "cli.hpp"
#include "clshade/demo.hpp"
#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade::cli {

namespace {
const char* kHelp =
    "usage: clshade render [--out F.png|F.exr] [--width W --height H] [--device D]\n"
    "                      [--scene NAME|S.json] [--precision P] [--shape S] [--aovs]\n"
    "                      [--cull-threshold T] [--light-heatmap F.png]\n"
    "Renders the embedded demo scene: spheres on a ground plane lit by directional, point and\n"
    "spot lights, with a flat-shaded and a smooth-shaded tessellated sphere. The G-buffer is\n"
    "computed on the host; shading runs on the OpenCL device.\n"
    "  --out F          output image (default render.png); PNG is clamped and sRGB-encoded,\n"
    "                   EXR is linear float (R, G, B; with --aovs also ambient/diffuse/specular;\n"
    "                   with --aovs or --cull-threshold also `lights`, the lights evaluated per\n"
    "                   pixel)\n"
    "  --width W        image width in pixels (default 800)\n"
    "  --height H       image height in pixels (default 600)\n"
    "  --device D       OpenCL device: P:D, gpu, cpu or part of a name (default: CLSHADE_DEVICE,\n"
    "                   else the first GPU, else the first CPU)\n"
    "  --scene S        an embedded scene name (default, many-lights; default: default) or a\n"
    "                   JSON scene file whose materials cover the demo's material indices\n"
    "  --precision P    reference, precise (default) or fast\n"
    "  --shape S        kernel shape: auto (default), vector or scalar\n"
    "  --aovs           EXR only: also write ambient.R/G/B, diffuse.R/G/B, specular.R/G/B\n"
    "                   and `lights`\n"
    "  --nonfinite P    samples with NaN or infinite positions or normals: reject (default,\n"
    "                   exit 2 naming the count and the first) or zero (shaded black, counted)\n"
    "  --cull-threshold T\n"
    "                   light culling per screen tile, T a number >= 0: every channel stays\n"
    "                   within T of the unculled result plus the precision bound; 0 leaves out\n"
    "                   only lights beyond their range (default: no culling)\n"
    "  --light-heatmap F.png\n"
    "                   also write a heat map of the lights evaluated per pixel (black\n"
    "                   background, dark blue for none up to pale yellow for the most) and print\n"
    "                   their min/mean/max\n";

// Anchors of the heat map's ramp, as sRGB codes, with CIE L* rising steadily from about 13 to
// 96 so that more lights always reads as brighter; the darkest is still clear of the black
// background. Interpolated linearly in sRGB codes, which are close to perceptually uniform.
constexpr std::array<std::array<double, 3>, 7> kRamp{{{38, 18, 92},
                                                      {72, 40, 160},
                                                      {40, 110, 185},
                                                      {30, 160, 150},
                                                      {110, 195, 80},
                                                      {225, 215, 50},
                                                      {255, 245, 190}}};

// The linear value whose sRGB code is `code`, so the PNG writer's encoding gives it back.
float srgb_decode(double code) {
  const double v = code / 255.0;
  return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

// Linear RGB of the ramp at t in [0, 1].
std::array<float, 3> ramp_color(double t) {
  const double x = std::clamp(t, 0.0, 1.0) * (kRamp.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(x), kRamp.size() - 2);
  const double f = x - static_cast<double>(i);
  std::array<float, 3> c{};
  for (int k = 0; k < 3; ++k) {
    c[k] = srgb_decode(std::round(kRamp[i][k] + f * (kRamp[i + 1][k] - kRamp[i][k])));
  }
  return c;
}

struct LightCounts {
  std::uint32_t min = 0, max = 0;
  double mean = 0.0;
};

// Writes the heat map of `lights` over the pixels `samples` shades; background stays black.
LightCounts write_light_heatmap(const std::string& path, int width, int height,
                                const Samples& samples, const std::vector<std::uint32_t>& lights) {
  LightCounts counts;
  std::size_t shaded = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    if (samples.masked_out(i)) continue;
    counts.min = shaded == 0 ? lights[i] : std::min(counts.min, lights[i]);
    counts.max = std::max(counts.max, lights[i]);
    sum += lights[i];
    ++shaded;
  }
  if (shaded > 0) counts.mean = sum / static_cast<double>(shaded);
  std::vector<float> rgb(3 * lights.size(), 0.0f);
  for (std::size_t i = 0; i < lights.size(); ++i) {
    if (samples.masked_out(i)) continue;
    const std::array<float, 3> c =
        ramp_color(counts.max == 0 ? 0.0 : static_cast<double>(lights[i]) / counts.max);
    std::copy(c.begin(), c.end(), rgb.begin() + 3 * i);
  }
  write_image(path, width, height, {{"", rgb.data()}});
  return counts;
}

}  // namespace

int run_render(const std::vector<std::string>& argv) {
  Args args(argv,
            {"out", "width", "height", "device", "scene", "precision", "shape", "nonfinite",
             "cull-threshold", "light-heatmap"},
            {"aovs"});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const std::string out_path = args.get("out", "render.png");
  const int width = args.get_int("width", 800, 1, 16384);
  const int height = args.get_int("height", 600, 1, 16384);
  ShadeOptions options = shade_options(args);
  options.image_width = static_cast<std::size_t>(width);
  check_image_extension(out_path);
  const std::string heatmap_path = args.get("light-heatmap");
  if (args.has("light-heatmap")) check_png_extension("light-heatmap", heatmap_path);
  check_aovs_output(args, out_path);
  std::vector<std::pair<std::string, std::string>> files{{"out", out_path}};
  if (args.has("light-heatmap")) files.push_back({"light-heatmap", heatmap_path});
  if (args.has("scene")) files.push_back({"scene", args.get("scene")});
  check_distinct_files(files);

  const std::string scene_arg = args.get("scene", "default");
  const bool is_file = scene_arg.find('/') != std::string::npos ||
                       (scene_arg.size() > 5 && scene_arg.substr(scene_arg.size() - 5) == ".json");
  Scene scene = is_file ? Scene::from_json_file(scene_arg) : embedded_scene(scene_arg);

  GBuffer gbuffer = render_demo_gbuffer(width, height, scene.eye());
  const Samples samples = gbuffer.samples.view();
  const std::size_t n = gbuffer.samples.size();

  Context context(args.get("device"));
  Shader shader(context);
  const bool lights_channel = wants_lights_channel(args, out_path);
  ShadeOutputs out(n, args.has("aovs"), lights_channel || args.has("light-heatmap"));
  ShadeStats stats = shader.shade(scene, samples, out.outputs(), options);

  write_image(out_path, width, height, out.layers(lights_channel));
  LightCounts counts;
  if (args.has("light-heatmap")) {
    counts = write_light_heatmap(heatmap_path, width, height, samples, out.lights());
  }

  const double sample_lights = static_cast<double>(n) * static_cast<double>(stats.lights);
  std::cout << "device:      " << context.device().describe() << "\n"
            << "scene:       " << scene_arg << " (" << stats.lights << " lights, "
            << scene.materials().size() << " materials)\n"
            << "samples:     " << n << " (" << width << "x" << height << ")\n"
            << "precision:   " << to_string(options.precision) << ", "
            << (stats.vector_width > 1 ? "vector kernel, " + std::to_string(stats.vector_width) +
                                             " samples per work-item"
                                       : std::string("scalar kernel"))
            << "\n"
            << std::fixed << std::setprecision(3) << "build:       " << stats.build_seconds * 1e3
            << " ms (program build, or load from the program cache)\n"
            << "kernel time: " << kernel_seconds(stats) * 1e3 << " ms\n"
            << "total time:  " << stats.total_seconds * 1e3 << " ms (with transfers and build)\n"
            << std::setprecision(2) << "throughput:  " << n / kernel_seconds(stats) / 1e6
            << " M samples/s, " << sample_lights / kernel_seconds(stats) / 1e9
            << " G sample-lights/s (kernel time)\n";
  print_cull_stats(std::cout, options, stats, n, shaded_samples(samples));
  if (args.has("light-heatmap")) {
    std::cout << std::setprecision(2) << "heat map:    lights per pixel min " << counts.min
              << ", mean " << counts.mean << ", max " << counts.max << " (geometry pixels)\n"
              << "wrote:       " << heatmap_path << "\n";
  }
  std::cout << "wrote:       " << out_path << "\n";
  return 0;
}

}  // namespace clshade::cli
