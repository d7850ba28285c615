// The host path over the caller's own arrays: interleaved positions, planar normals, 16-bit
// material indices and a mask in, sized views out; then a mistake and the error it gets.
#include <clshade/clshade.hpp>
#include <cstdint>
#include <cstdio>
#include <vector>

int main() {
  const clshade::Scene scene = clshade::embedded_scene("default");
  // Four samples on the plane y = 0, facing up; the last one is background.
  const std::vector<float> xyz = {0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 1};
  const std::vector<float> nx(4, 0.0f), ny(4, 1.0f), nz(4, 0.0f);
  const std::vector<std::uint16_t> material = {0, 2, 3, 0};
  const std::vector<std::uint8_t> mask = {1, 1, 1, 0};

  clshade::Samples samples;
  samples.positions = clshade::Vec3Input::interleaved(xyz);  // 3 floats per element
  samples.normals = clshade::Vec3Input::planar(nx, ny, nz);  // need not be unit length
  samples.material_u16 = material.data();
  samples.material_count = material.size();
  samples.mask = mask.data();
  samples.mask_count = mask.size();

  std::vector<float> rgb(3 * 4), diffuse(3 * 4);
  clshade::Outputs out;
  out.rgb = rgb;  // a Span: the array and its length
  out.diffuse = diffuse;

  clshade::ShadeOptions options;  // Precise, the kernel shape for the device, and so on
  options.nonfinite = clshade::NonFinitePolicy::ShadeAsZero;

  clshade::Context context;
  const clshade::Shader shader(context);
  shader.prepare(scene, options);  // the compile happens here, not in the first frame
  const clshade::ShadeStats stats = shader.shade(scene, samples, out, options);
  std::printf("%zu samples, %zu lights, %.3f ms", stats.samples, stats.lights,
              1e3 * stats.total_seconds);
  if (stats.kernel_seconds) std::printf(" (kernels %.3f ms)", 1e3 * *stats.kernel_seconds);
  std::printf("\n");

  // A mistake is an InputError that says what is wrong, raised before anything is written.
  try {
    out.rgb = clshade::Span<float>(rgb.data(), 4);  // 4 floats for 4 samples: too short
    shader.shade(scene, samples, out, options);
    return 1;
  } catch (const clshade::InputError& e) {
    std::printf("rejected: %s\n", e.what());
  }
  return rgb[9] == 0.0f && rgb[10] == 0.0f && rgb[11] == 0.0f ? 0 : 1;  // the background
}
