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
    "                     [--device D] [--precision P] [--shape S]\n"
    "Shades an OpenEXR G-buffer (channels P.X P.Y P.Z, N.X N.Y N.Z, optional material and A,\n"
    "or Blender's <layer>.Position.* / <layer>.Normal.*) with the lights and materials of a\n"
    "JSON scene (docs/SCENE_FORMAT.md).\n"
    "  --out F          EXR: linear float channels R, G, B; PNG: clamped, sRGB, 8-bit\n"
    "  --aovs           EXR only: also write ambient.R/G/B, diffuse.R/G/B, specular.R/G/B\n"
    "  --device D       OpenCL device: P:D, gpu, cpu or part of a name\n"
    "  --precision P    reference, precise (default) or fast\n"
    "  --shape S        kernel shape: auto (default), vector or scalar\n"
    "  --nonfinite P    samples with NaN or infinite positions or normals: reject (default,\n"
    "                   exit 2 naming the count and the first) or zero (shaded black, counted)\n";
}

int run_shade(const std::vector<std::string>& argv) {
  Args args(argv, {"scene", "gbuffer", "out", "device", "precision", "shape", "nonfinite"},
            {"aovs"});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const std::string scene_path = args.require("scene");
  const std::string gbuffer_path = args.require("gbuffer");
  const std::string out_path = args.require("out");
  const ShadeOptions options = shade_options(args);
  check_image_extension(out_path);
  const bool aovs = args.has("aovs");

  // Everything that can be wrong with the input is found before the device does any work.
  Scene scene = Scene::from_json_file(scene_path);
  GBuffer gbuffer = load_gbuffer_exr(gbuffer_path);
  const std::size_t n = gbuffer.samples.size();

  Context context(args.get("device"));
  Shader shader(context);
  std::vector<float> rgb(3 * n), ambient, diffuse, specular;
  Outputs out;
  out.rgb = rgb.data();
  out.size = n;
  if (aovs) {
    for (auto* v : {&ambient, &diffuse, &specular}) v->resize(3 * n);
    out.ambient = ambient.data();
    out.diffuse = diffuse.data();
    out.specular = specular.data();
  }
  ShadeStats stats;
  try {
    stats = shader.shade(scene, gbuffer.samples.view(), out, options);
  } catch (const InputError& e) {
    throw InputError(gbuffer_path + ": " + e.what());
  }
  std::vector<ImageLayer> layers{{"", rgb.data()}};
  if (aovs) {
    layers.push_back({"ambient", ambient.data()});
    layers.push_back({"diffuse", diffuse.data()});
    layers.push_back({"specular", specular.data()});
  }
  write_image(out_path, gbuffer.width, gbuffer.height, layers);
  std::cout << "device:      " << context.device().describe() << "\n"
            << "samples:     " << n << " (" << gbuffer.width << "x" << gbuffer.height << "), "
            << stats.lights << " lights"
            << (stats.nonfinite_samples ? ", " + std::to_string(stats.nonfinite_samples) +
                                              " non-finite samples shaded as 0"
                                        : std::string())
            << "\n"
            << std::fixed << std::setprecision(3) << "kernel time: " << stats.kernel_seconds * 1e3
            << " ms\n"
            << "total time:  " << stats.total_seconds * 1e3 << " ms\n"
            << "wrote:       " << out_path << "\n";
  return 0;
}

}  // namespace clshade::cli
