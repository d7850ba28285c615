#include "clshade/samples.hpp"

#include <cstring>
#include <string>

#include "clshade/errors.hpp"

namespace clshade {

Vec3Input Vec3Input::planar(const float* x, const float* y, const float* z, std::size_t count) {
  Vec3Input v;
  v.x = x;
  v.y = y;
  v.z = z;
  v.count = count;
  return v;
}

Vec3Input Vec3Input::planar(Span<const float> x, Span<const float> y, Span<const float> z) {
  if (x.size != y.size || x.size != z.size) {
    throw InputError("planar arrays have mismatched lengths: x " + std::to_string(x.size) + ", y " +
                     std::to_string(y.size) + ", z " + std::to_string(z.size));
  }
  return planar(x.data, y.data, z.data, x.size);
}

Vec3Input Vec3Input::planar(const std::vector<float>& x, const std::vector<float>& y,
                            const std::vector<float>& z) {
  return planar(Span<const float>(x), Span<const float>(y), Span<const float>(z));
}

Vec3Input Vec3Input::interleaved(const float* data, std::size_t count, std::size_t stride_bytes) {
  if (stride_bytes < 3 * sizeof(float)) {
    throw InputError("interleaved stride of " + std::to_string(stride_bytes) +
                     " bytes is smaller than 3 floats");
  }
  Vec3Input v;
  v.interleaved_data = data;
  v.stride_bytes = stride_bytes;
  v.count = count;
  return v;
}

Vec3Input Vec3Input::interleaved(const std::vector<float>& data, std::size_t components) {
  if (components < 3 || data.size() % components != 0) {
    throw InputError("interleaved array of " + std::to_string(data.size()) +
                     " floats is not a whole number of " + std::to_string(components) +
                     "-component elements");
  }
  return interleaved(data.data(), data.size() / components, components * sizeof(float));
}

void Vec3Input::get(std::size_t i, float out[3]) const {
  if (is_planar()) {
    out[0] = x[i];
    out[1] = y[i];
    out[2] = z[i];
  } else {
    // memcpy: a byte stride need not keep floats aligned.
    std::memcpy(out, reinterpret_cast<const char*>(interleaved_data) + i * stride_bytes,
                3 * sizeof(float));
  }
}

void SampleBuffer::resize(std::size_t n) {
  for (auto* v : {&px, &py, &pz, &nx, &ny, &nz}) v->resize(n);
  if (!material.empty()) material.resize(n);
  if (!mask.empty()) mask.resize(n);
}

Samples SampleBuffer::view() const {
  // Samples carries one count per Vec3Input: arrays of different lengths would be read past the
  // shorter one's end.
  const std::vector<float>* arrays[6] = {&px, &py, &pz, &nx, &ny, &nz};
  const char* names[6] = {"px", "py", "pz", "nx", "ny", "nz"};
  for (int k = 1; k < 6; ++k) {
    if (arrays[k]->size() != px.size())
      throw InputError("SampleBuffer::" + std::string(names[k]) + " holds " +
                       std::to_string(arrays[k]->size()) + " values and px " +
                       std::to_string(px.size()) +
                       "; every array needs one value per sample (SampleBuffer::resize)");
  }
  Samples s;
  s.positions = Vec3Input::planar(px.data(), py.data(), pz.data(), px.size());
  s.normals = Vec3Input::planar(nx.data(), ny.data(), nz.data(), nx.size());
  if (!material.empty()) {
    s.material_u32 = material.data();
    s.material_count = material.size();
  }
  if (!mask.empty()) {
    s.mask = mask.data();
    s.mask_count = mask.size();
  }
  return s;
}

void OutputBuffer::resize(std::size_t samples, bool terms, bool light_counts, bool double_rgb) {
  rgb.assign(3 * samples, 0.0f);
  for (auto* v : {&ambient, &diffuse, &specular}) {
    if (terms)
      v->assign(3 * samples, 0.0f);
    else
      v->clear();
  }
  if (light_counts)
    lights.assign(samples, 0u);
  else
    lights.clear();
  if (double_rgb)
    rgb_double.assign(3 * samples, 0.0);
  else
    rgb_double.clear();
}

Outputs OutputBuffer::view() {
  Outputs o;
  o.rgb = rgb;
  if (!ambient.empty()) o.ambient = ambient;
  if (!diffuse.empty()) o.diffuse = diffuse;
  if (!specular.empty()) o.specular = specular;
  if (!lights.empty()) o.lights = lights;
  if (!rgb_double.empty()) o.rgb_double = rgb_double;
  return o;
}

}  // namespace clshade
