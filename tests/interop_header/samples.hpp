// What both include-order units shade and how they check it. No OpenCL header here, so that it
// cannot change either unit's include order.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "clshade/clshade.hpp"

namespace clshade::interop_header {

// `n` samples on a disc of the ground, facing up, with every material of the default scene.
inline SampleBuffer ground_samples(std::size_t n) {
  SampleBuffer s;
  s.resize(n);
  s.material.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float t = 0.37f * static_cast<float>(i), r = 3.0f * std::sqrt(float(i) / float(n));
    s.px[i] = r * std::cos(t);
    s.pz[i] = r * std::sin(t);
    s.ny[i] = 1.0f;
    s.nx[i] = 0.1f * std::sin(3.0f * t);
    s.material[i] = static_cast<std::uint32_t>(i % 8);
  }
  return s;
}

// Within the precise mode's bound of the double reference (docs/NUMERICS.md): 64 * 2^-23 *
// (1 + p) * |ref| + 2^-24, p the largest shininess or spot exponent.
inline void expect_matches_reference(const Scene& scene, const SampleBuffer& s,
                                     const std::vector<float>& got) {
  std::vector<double> ref(3 * s.size());
  shade_reference(scene, s.view(), ref.data());
  double p = 0;
  for (const Material& m : scene.materials()) p = std::max<double>(p, m.shininess);
  for (const Light& l : scene.lights())
    if (has_cone(l)) p = std::max<double>(p, l.exponent);
  ASSERT_EQ(got.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double tol =
        64.0 * std::ldexp(1.0, -23) * (1.0 + p) * std::abs(ref[k]) + std::ldexp(1.0, -24);
    ASSERT_LE(std::abs(got[k] - ref[k]), tol) << "sample " << k / 3 << " channel " << k % 3
                                              << ": got " << got[k] << ", reference " << ref[k];
  }
}

}  // namespace clshade::interop_header
