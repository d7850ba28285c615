#include <iomanip>
#include <iostream>

#include "cli.hpp"
#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade::cli {

namespace {
const char* kHelp =
    "usage: clshade shade --scene S.json --gbuffer G.exr --out F.exr|F.png [--aovs]\n"
    "                     [--device D] [--precision P] [--shape S] [--cull-threshold T]\n"
    "Shades an OpenEXR G-buffer (channels P.X P.Y P.Z, N.X N.Y N.Z, optional material and A,\n"
    "or Blender's <layer>.Position.* / <layer>.Normal.*) with the lights and materials of a\n"
    "JSON scene (docs/SCENE_FORMAT.md).\n"
    "  --out F          EXR: linear float channels R, G, B; PNG: clamped, sRGB, 8-bit\n"
    "  --aovs           EXR only: also write ambient.R/G/B, diffuse.R/G/B, specular.R/G/B\n"
    "                   and `lights`, the lights evaluated per pixel\n"
    "  --device D       OpenCL device: P:D, gpu, cpu or part of a name\n"
    "  --precision P    reference, precise (default) or fast\n"
    "  --shape S        kernel shape: auto (default), vector or scalar\n"
    "  --nonfinite P    samples with NaN or infinite positions or normals: reject (default,\n"
    "                   exit 2 naming the count and the first) or zero (shaded black, counted)\n"
    "  --cull-threshold T\n"
    "                   light culling per screen tile, T a number >= 0: every channel stays\n"
    "                   within T of the unculled result plus the precision bound; 0 leaves out\n"
    "                   only lights beyond their range (default: no culling). EXR output also\n"
    "                   gets the `lights` channel\n";
}

int run_shade(const std::vector<std::string>& argv) {
  Args args(
      argv,
      {"scene", "gbuffer", "out", "device", "precision", "shape", "nonfinite", "cull-threshold"},
      {"aovs"});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const std::string scene_path = args.require("scene");
  const std::string gbuffer_path = args.require("gbuffer");
  const std::string out_path = args.require("out");
  ShadeOptions options = shade_options(args);
  check_image_extension(out_path);
  check_aovs_output(args, out_path);
  check_distinct_files({{"scene", scene_path}, {"gbuffer", gbuffer_path}, {"out", out_path}});

  // Everything that can be wrong with the input is found before the device does any work.
  Scene scene = Scene::from_json_file(scene_path);
  GBuffer gbuffer = load_gbuffer_exr(gbuffer_path);
  const std::size_t n = gbuffer.samples.size();
  options.image_width = static_cast<std::size_t>(gbuffer.width);

  Context context(args.get("device"));
  Shader shader(context);
  const bool lights_channel = wants_lights_channel(args, out_path);
  ShadeOutputs out(n, args.has("aovs"), lights_channel);
  ShadeStats stats;
  try {
    stats = shader.shade(scene, gbuffer.samples.view(), out.outputs(), options);
  } catch (const InputError& e) {
    throw InputError(gbuffer_path + ": " + e.what());
  }
  write_image(out_path, gbuffer.width, gbuffer.height, out.layers(lights_channel));
  std::cout << "device:      " << context.device().describe() << "\n"
            << "samples:     " << n << " (" << gbuffer.width << "x" << gbuffer.height << "), "
            << stats.lights << " lights"
            << (stats.nonfinite_samples ? ", " + std::to_string(stats.nonfinite_samples) +
                                              " non-finite samples shaded as 0"
                                        : std::string())
            << "\n"
            << std::fixed << std::setprecision(3) << "kernel time: " << kernel_seconds(stats) * 1e3
            << " ms\n"
            << "total time:  " << stats.total_seconds * 1e3 << " ms\n";
  print_cull_stats(std::cout, options, stats, n, shaded_samples(gbuffer.samples.view()));
  std::cout << "wrote:       " << out_path << "\n";
  return 0;
}

}  // namespace clshade::cli
