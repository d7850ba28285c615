// Uses clshade::io as an outside project would: the demo G-buffer saved as OpenEXR and read
// back, shaded with the embedded default scene and written as PNG and EXR, in the working
// directory. Exit code 0 only when the G-buffer comes back unchanged and both images exist.
#include <clshade/clshade.hpp>
#include <clshade/demo.hpp>
#include <clshade/image_io.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>

int main() {
  try {
    const clshade::Scene scene = clshade::embedded_scene("default");
    const clshade::GBuffer saved = clshade::render_demo_gbuffer(64, 48, scene.eye());
    clshade::save_gbuffer_exr("gbuffer.exr", saved);
    const clshade::GBuffer loaded = clshade::load_gbuffer_exr("gbuffer.exr");
    const clshade::SampleBuffer& a = saved.samples;
    const clshade::SampleBuffer& b = loaded.samples;
    if (loaded.width != saved.width || loaded.height != saved.height || a.px != b.px ||
        a.py != b.py || a.pz != b.pz || a.nx != b.nx || a.ny != b.ny || a.nz != b.nz ||
        a.material != b.material || a.mask != b.mask) {
      std::fprintf(stderr, "the G-buffer read back differs from the one written\n");
      return 1;
    }
    clshade::Context context;
    clshade::OutputBuffer out;
    out.resize(loaded.samples.size());
    clshade::Shader(context).shade(scene, loaded.samples.view(), out.view());
    for (const char* name : {"render.png", "render.exr"}) {
      clshade::write_image(name, loaded.width, loaded.height, {{"", out.rgb.data()}});
      if (!(std::filesystem::file_size(name) > 0)) {
        std::fprintf(stderr, "%s is empty\n", name);
        return 1;
      }
    }
    std::printf("G-buffer round trip and both images written\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
