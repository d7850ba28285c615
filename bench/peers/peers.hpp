// The implementations clshade is compared with, each on the same samples and the same scene.
#pragma once

#include <cstddef>
#include <string>

#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "host_scene.hpp"

namespace clshade::bench {

struct PlanarSamples {
  std::size_t count = 0;
  const float *px, *py, *pz, *nx, *ny, *nz;
};

// One thread, float, one sample at a time (peers/scalar.cpp).
void shade_scalar_float(const HostScene& scene, const PlanarSamples& in, float* rgb);

// Every core through OpenMP, float, blocks of samples in SIMD lanes (peers/openmp.cpp).
void shade_openmp_float(const HostScene& scene, const PlanarSamples& in, float* rgb);
int openmp_threads();
// The compiler flags openmp.cpp was built with, for the report.
const char* openmp_flags();

// The kernel a user would write first (peers/naive.cl): one sample per work-item, a loop over
// the lights, float3, normalize and pow. Runs on the clshade context's device and queue.
class NaiveKernel {
 public:
  explicit NaiveKernel(Context& context);
  ~NaiveKernel();
  NaiveKernel(const NaiveKernel&) = delete;
  NaiveKernel& operator=(const NaiveKernel&) = delete;

  double build_seconds_cold() const { return build_cold_; }
  double build_seconds_warm() const { return build_warm_; }

  struct Timing {
    double kernel_seconds;      // event profiling of the kernel alone
    double end_to_end_seconds;  // buffers, upload, kernel, read-back
  };
  // Shades `in` into `rgb` (3 floats per sample).
  Timing run(const Scene& scene, const PlanarSamples& in, float* rgb);

 private:
  struct Impl;
  Impl* impl_;
  double build_cold_ = 0.0, build_warm_ = 0.0;
};

}  // namespace clshade::bench
