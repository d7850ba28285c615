// Sample buffers on the host: positions, normals, optional material indices and mask.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace clshade {

// A pointer and the number of elements it holds: what every output array (and the planar input
// arrays, where the caller has them) is passed as, so that an array too short for the call is an
// InputError naming it, never a write past its end. Made from a std::vector (which keeps no
// ownership: the vector must outlive the call) or from a pointer and a size the caller vouches
// for.
template <typename T>
struct Span {
  T* data = nullptr;
  std::size_t size = 0;

  Span() = default;
  Span(T* d, std::size_t n) : data(d), size(n) {}
  template <typename U, typename A,
            typename = std::enable_if_t<std::is_same_v<std::remove_const_t<T>, U>>>
  Span(std::vector<U, A>& v) : data(v.data()), size(v.size()) {}  // NOLINT: implicit by design
  template <
      typename U, typename A,
      typename = std::enable_if_t<std::is_const_v<T> && std::is_same_v<std::remove_const_t<T>, U>>>
  Span(const std::vector<U, A>& v) : data(v.data()), size(v.size()) {}  // NOLINT

  bool empty() const { return data == nullptr; }
  explicit operator bool() const { return data != nullptr; }
};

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
  // Throws InputError when the three arrays' sizes differ.
  static Vec3Input planar(Span<const float> x, Span<const float> y, Span<const float> z);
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
  // Throws InputError when the six arrays' lengths differ.
  Samples view() const;
};

// Output arrays: interleaved linear RGB, 3 floats per sample. `rgb` is required; the separate
// ambient (including emission), diffuse and specular terms are optional. The beauty `rgb` equals
// their sum, then clamped if the scene asks; the separate terms are never clamped. Each array
// must hold (at least) 3 values per sample, `lights` 1; a shorter one is an InputError that names
// it, raised before anything is written.
struct Outputs {
  Span<float> rgb;
  Span<float> ambient;
  Span<float> diffuse;
  Span<float> specular;
  // Optional: the number of lights evaluated for each sample (every light without culling; the
  // sample's tile list with ShadeOptions::cull_threshold; 0 for masked-out and non-finite
  // samples).
  Span<std::uint32_t> lights;
  // Precision::Reference only: the full double-precision beauty, 3 doubles per sample.
  Span<double> rgb_double;
};

// Owning storage for Outputs, sized for a number of samples.
struct OutputBuffer {
  std::vector<float> rgb, ambient, diffuse, specular;
  std::vector<std::uint32_t> lights;
  std::vector<double> rgb_double;

  // The beauty for `samples` samples, and the separate terms, the light counts and the double
  // beauty when asked for; arrays not asked for are emptied.
  void resize(std::size_t samples, bool terms = false, bool light_counts = false,
              bool double_rgb = false);
  Outputs view();
};

}  // namespace clshade
