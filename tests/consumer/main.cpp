// Shades a few samples of a one-material, one-light scene built in code on the default OpenCL
// device and compares them with the double-precision host reference, and reads the installed
// scenes (CONSUMER_SCENE_DIR, the package's clshade_SCENE_DIR). Exit code 0 only when every value
// is finite and close to the reference and every installed scene is the library's embedded one.
#include <clshade/clshade.hpp>
#include <clshade/opencl_interop.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

int main() {
  try {
    clshade::SceneDesc desc;
    desc.eye = {0.5f, 1.0f, 4.0f};
    desc.ambient = {0.1f, 0.1f, 0.1f};
    desc.specular_model = clshade::SpecularModel::Phong;
    clshade::Material material;
    material.name = "plastic";
    material.ambient = {0.2f, 0.1f, 0.1f};
    material.diffuse = {0.7f, 0.3f, 0.2f};
    material.specular = {0.5f, 0.5f, 0.5f};
    material.shininess = 16.0f;
    desc.materials.push_back(material);
    clshade::Light light;
    light.type = clshade::LightType::Point;
    light.position = {1.0f, 2.0f, 3.0f};
    light.color = {1.0f, 0.9f, 0.8f};
    light.ambient = {0.05f, 0.05f, 0.05f};
    light.attenuation = {1.0f, 0.1f, 0.01f};
    desc.lights.push_back(light);
    const clshade::Scene scene(desc);

    // Points on the plane z = 0 with slightly tilted, unnormalised normals.
    const std::size_t n = 8;
    clshade::SampleBuffer buffer;
    buffer.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      buffer.px[i] = -1.0f + 0.25f * static_cast<float>(i);
      buffer.py[i] = 0.5f - 0.1f * static_cast<float>(i);
      buffer.pz[i] = 0.0f;
      buffer.nx[i] = 0.1f * static_cast<float>(i) - 0.3f;
      buffer.ny[i] = 0.2f;
      buffer.nz[i] = 2.0f;
    }

    clshade::Context context;
    std::printf("device: %s\n", context.device().describe().c_str());
    if (clshade::opencl_context(context) == nullptr) {
      std::fprintf(stderr, "opencl_context() returned null\n");
      return 1;
    }
    clshade::Shader shader(context);
    std::vector<float> rgb(3 * n), ambient(3 * n), diffuse(3 * n), specular(3 * n);
    clshade::Outputs out;
    out.rgb = rgb;
    out.ambient = ambient;
    out.diffuse = diffuse;
    out.specular = specular;
    const clshade::ShadeStats stats = shader.shade(scene, buffer.view(), out);
    if (stats.samples != n) {
      std::fprintf(stderr, "ShadeStats::samples is %zu, expected %zu\n", stats.samples, n);
      return 1;
    }

    int failures = 0;
    double lit = 0.0;
    auto check = [&](const char* what, std::size_t i, const float* got,
                     const clshade::DVec3& want) {
      for (int c = 0; c < 3; ++c) {
        const double g = got[3 * i + c], w = want[c];
        if (!std::isfinite(g) || std::fabs(g - w) > 1e-4 + 1e-4 * std::fabs(w)) {
          std::fprintf(stderr, "sample %zu %s[%d]: got %.9g, reference %.9g\n", i, what, c, g, w);
          ++failures;
        }
      }
    };
    for (std::size_t i = 0; i < n; ++i) {
      const clshade::ReferenceSample ref =
          clshade::shade_reference_sample(scene, {buffer.px[i], buffer.py[i], buffer.pz[i]},
                                          {buffer.nx[i], buffer.ny[i], buffer.nz[i]}, 0);
      check("rgb", i, rgb.data(), ref.rgb);
      check("ambient", i, ambient.data(), ref.ambient);
      check("diffuse", i, diffuse.data(), ref.diffuse);
      check("specular", i, specular.data(), ref.specular);
      lit += ref.diffuse[0] + ref.specular[0];
    }
    // Guards against a scene (or reference) that shades everything black, which would pass.
    if (!(lit > 0.1)) {
      std::fprintf(stderr,
                   "the reference shades the samples black (sum %g); the check means nothing\n",
                   lit);
      return 1;
    }
    if (failures != 0) {
      std::fprintf(stderr, "%d values differ from the reference\n", failures);
      return 1;
    }
    std::printf("%zu samples match the reference\n", n);

    for (const std::string& name : clshade::embedded_scene_names()) {
      const std::string path = std::string(CONSUMER_SCENE_DIR) + "/" + name + ".json";
      const clshade::Scene installed = clshade::Scene::from_json_file(path);
      if (clshade::scene_to_json(installed.desc()) !=
          clshade::scene_to_json(clshade::embedded_scene(name).desc())) {
        std::fprintf(stderr, "%s differs from the embedded scene '%s'\n", path.c_str(),
                     name.c_str());
        return 1;
      }
      std::printf("%s is the embedded scene '%s'\n", path.c_str(), name.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
