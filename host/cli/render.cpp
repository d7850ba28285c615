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
    "Renders the embedded demo scene: spheres on a ground plane lit by directional, point and\n"
    "spot lights, with a flat-shaded and a smooth-shaded tessellated sphere. The G-buffer is\n"
    "computed on the host; shading runs on the OpenCL device.\n"
    "  --out F          output image (default render.png); PNG is clamped and sRGB-encoded,\n"
    "                   EXR is linear float (R, G, B; with --aovs also ambient/diffuse/specular)\n"
    "  --width W        image width in pixels (default 800)\n"
    "  --height H       image height in pixels (default 600)\n"
    "  --device D       OpenCL device: P:D, gpu, cpu or part of a name (default: CLSHADE_DEVICE,\n"
    "                   else the first GPU, else the first CPU)\n"
    "  --scene S        an embedded scene name (default: default) or a JSON scene file whose\n"
    "                   materials cover the demo's material indices\n"
    "  --precision P    reference, precise (default) or fast\n"
    "  --shape S        kernel shape: auto (default), vector or scalar\n"
    "  --nonfinite P    samples with NaN or infinite positions or normals: reject (default,\n"
    "                   exit 2 naming the count and the first) or zero (shaded black, counted)\n";
}

int run_render(const std::vector<std::string>& argv) {
  Args args(argv, {"out", "width", "height", "device", "scene", "precision", "shape", "nonfinite"},
            {"aovs"});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const std::string out_path = args.get("out", "render.png");
  const int width = args.get_int("width", 800, 1, 16384);
  const int height = args.get_int("height", 600, 1, 16384);
  const ShadeOptions options = shade_options(args);
  check_image_extension(out_path);

  const std::string scene_arg = args.get("scene", "default");
  const bool is_file = scene_arg.find('/') != std::string::npos ||
                       (scene_arg.size() > 5 && scene_arg.substr(scene_arg.size() - 5) == ".json");
  Scene scene = is_file ? Scene::from_json_file(scene_arg) : embedded_scene(scene_arg);

  GBuffer gbuffer = render_demo_gbuffer(width, height, scene.eye());
  const std::size_t n = gbuffer.samples.size();

  Context context(args.get("device"));
  Shader shader(context);
  std::vector<float> rgb(3 * n), ambient, diffuse, specular;
  Outputs out;
  out.rgb = rgb.data();
  out.size = n;
  const bool aovs = args.has("aovs");
  if (aovs) {
    for (auto* v : {&ambient, &diffuse, &specular}) v->resize(3 * n);
    out.ambient = ambient.data();
    out.diffuse = diffuse.data();
    out.specular = specular.data();
  }
  ShadeStats stats = shader.shade(scene, gbuffer.samples.view(), out, options);

  std::vector<ImageLayer> layers{{"", rgb.data()}};
  if (aovs) {
    layers.push_back({"ambient", ambient.data()});
    layers.push_back({"diffuse", diffuse.data()});
    layers.push_back({"specular", specular.data()});
  }
  write_image(out_path, width, height, layers);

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
            << "kernel time: " << stats.kernel_seconds * 1e3 << " ms\n"
            << "total time:  " << stats.total_seconds * 1e3 << " ms (with transfers and build)\n"
            << std::setprecision(2) << "throughput:  " << n / stats.kernel_seconds / 1e6
            << " M samples/s, " << sample_lights / stats.kernel_seconds / 1e9
            << " G sample-lights/s (kernel time)\n"
            << "wrote:       " << out_path << "\n";
  return 0;
}

}  // namespace clshade::cli
