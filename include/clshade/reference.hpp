// The scalar reference: the shading model evaluated in double precision on the host, one sample
// at a time, written independently of the OpenCL kernels. Use it to check a device.
#pragma once

#include <array>
#include <cstddef>

#include "clshade/samples.hpp"
#include "clshade/scene.hpp"

namespace clshade {

using DVec3 = std::array<double, 3>;

struct ReferenceSample {
  DVec3 ambient{0, 0, 0};  // emission + k_a c_a + sum att spot k_a a_i
  DVec3 diffuse{0, 0, 0};
  DVec3 specular{0, 0, 0};
  DVec3 rgb{0, 0, 0};  // sum of the three, clamped to [0, 1] when the scene asks
};

// One sample; position and normal as given (the normal need not be unit length).
ReferenceSample shade_reference_sample(const Scene& scene, const DVec3& position,
                                       const DVec3& normal, std::size_t material_index);

// Every sample; masked-out samples get 0. Any pointer but rgb may be null; arrays hold
// 3 doubles per sample.
void shade_reference(const Scene& scene, const Samples& samples, double* rgb,
                     double* ambient = nullptr, double* diffuse = nullptr,
                     double* specular = nullptr);

}  // namespace clshade
