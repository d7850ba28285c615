// Shades two samples with the default scene, which is built into the library: it runs from any
// directory. The README quotes this file.
#include <clshade/clshade.hpp>

int main() {
  clshade::Context context;  // device from CLSHADE_DEVICE, else the first GPU, else a CPU
  clshade::Scene scene = clshade::embedded_scene("default");  // or Scene::from_json_file(path)
  clshade::SampleBuffer samples;  // planar arrays; no material indices: material 0
  samples.px = {0.0f, 1.0f};
  samples.py = {0.0f, 0.0f};
  samples.pz = {0.0f, 0.0f};
  samples.nx = {0.0f, 0.0f};
  samples.ny = {1.0f, 1.0f};
  samples.nz = {0.0f, 0.0f};
  clshade::OutputBuffer out;  // or clshade::Outputs over your own arrays, with their sizes
  out.resize(samples.size());
  clshade::Shader shader(context);
  clshade::ShadeStats stats = shader.shade(scene, samples.view(), out.view());
  return stats.samples == samples.size() ? 0 : 1;
}
