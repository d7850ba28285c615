// Sample buffers on the host: positions, normals, optional material indices and mask.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clshade {

// A read-only view of float3 data: either three planar arrays or one interleaved array whose
// elements are `stride_bytes` apart (12 for xyz, 16 for xyzw, more for a vertex struct).
struct Vec3Input {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* z = nullptr;
  const float* interleaved_data = nullptr;
  std::size_t stride_bytes = 0;
  std::size_t count = 0;

  static Vec3Input planar(const float* x, const float* y, const float* z, std::size_t count);
  static Vec3Input planar(const std::vector<float>& x, const std::vector<float>& y,
                          const std::vector<float>& z);
  static Vec3Input interleaved(const float* data, std::size_t count,
                               std::size_t stride_bytes = 3 * sizeof(float));
  // `data.size()` must be a multiple of components (3 for xyz, 4 for xyzw).
  static Vec3Input interleaved(const std::vector<float>& data, std::size_t components = 3);

  bool is_planar() const { return interleaved_data == nullptr; }
  bool empty() const { return x == nullptr && interleaved_data == nullptr; }
  // Element i as three floats (for host-side code such as the reference).
  void get(std::size_t i, float out[3]) const;
};

struct Samples {
  Vec3Input positions;
  Vec3Input normals;  // need not be unit length; clshade normalises them
  // Optional per-sample material indices; at most one of the two. Without them, material 0.
  const std::uint16_t* material_u16 = nullptr;
  const std::uint32_t* material_u32 = nullptr;
  std::size_t material_count = 0;  // length of the index array
  // Optional mask: samples with mask[i] == 0 are background and get output 0.
  const std::uint8_t* mask = nullptr;
  std::size_t mask_count = 0;

  std::size_t size() const { return positions.count; }
  bool has_materials() const { return material_u16 != nullptr || material_u32 != nullptr; }
  std::uint32_t material(std::size_t i) const {
    return material_u32 ? material_u32[i] : material_u16 ? material_u16[i] : 0u;
  }
  bool masked_out(std::size_t i) const { return mask != nullptr && mask[i] == 0; }
};

// Owning storage, convenient for tests and tools: planar arrays.
struct SampleBuffer {
  std::vector<float> px, py, pz, nx, ny, nz;
  std::vector<std::uint32_t> material;  // empty: material 0 everywhere
  std::vector<std::uint8_t> mask;       // empty: every sample shaded

  std::size_t size() const { return px.size(); }
  void resize(std::size_t n);
  Samples view() const;
};

// Output arrays: interleaved linear RGB, 3 floats per sample. `rgb` is required; the separate
// ambient (including emission), diffuse and specular terms are optional. The beauty `rgb` equals
// their sum, then clamped if the scene asks; the separate terms are never clamped.
struct Outputs {
  float* rgb = nullptr;
  float* ambient = nullptr;
  float* diffuse = nullptr;
  float* specular = nullptr;
  // Optional: the number of lights evaluated for each sample, one value per sample (every
  // light without culling; the sample's tile list with ShadeOptions::cull_threshold; 0 for
  // masked-out and non-finite samples).
  std::uint32_t* lights = nullptr;
  std::size_t size = 0;  // samples each array holds (each array is 3 * size floats)
  // Precision::Reference only: the full double-precision beauty, 3 doubles per sample.
  double* rgb_double = nullptr;
};

}  // namespace clshade
