// clshade::io: a G-buffer (here the demo geometry's) saved as OpenEXR and read back, as
// `clshade shade` reads one, then shaded and written as images. Files go to argv[1], else ".".
#include <clshade/clshade.hpp>
#include <clshade/demo.hpp>
#include <clshade/image_io.hpp>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const clshade::Scene scene = clshade::embedded_scene("default");
  clshade::save_gbuffer_exr(dir + "/gbuffer.exr",
                            clshade::render_demo_gbuffer(320, 240, scene.eye()));
  const clshade::GBuffer g = clshade::load_gbuffer_exr(dir + "/gbuffer.exr");

  clshade::OutputBuffer out;
  out.resize(g.samples.size(), /*terms=*/true);
  clshade::Context context;
  clshade::Shader(context).shade(scene, g.samples.view(), out.view());
  // EXR: linear float, a channel group per layer. PNG: the first layer, clamped, sRGB, 8-bit.
  clshade::write_image(dir + "/demo.exr", g.width, g.height,
                       {{"", out.rgb.data()}, {"diffuse", out.diffuse.data()}});
  clshade::write_image(dir + "/demo.png", g.width, g.height, {{"", out.rgb.data()}});

  // Writes go to a temporary file that is renamed over the target: a failure leaves no file,
  // and its message names the caller's path.
  try {
    clshade::write_image(dir + "/missing/demo.png", g.width, g.height, {{"", out.rgb.data()}});
    return 1;
  } catch (const clshade::InputError& e) {
    std::printf("%s\n", e.what());
  }
  return 0;
}
