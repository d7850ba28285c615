// The device's ceilings, from the bench's own micro-kernels (roofline.cl), with event timing.
#pragma once

#include <vector>

#include "clshade/context.hpp"
#include "report.hpp"

namespace clshade::bench {

struct Roofline {
  // Rates from the median repetition, like every other figure of the bench.
  double fp32_flops_per_s = 0.0;
  double fp64_flops_per_s = 0.0;  // 0 without cl_khr_fp64
  double stream_bytes_per_s = 0.0;
  std::vector<Result> rows;

  // The throughput in sample-lights/s that a kernel doing `flops` and moving `bytes` per
  // sample-light cannot exceed on this device: the lower of the compute and bandwidth bounds.
  double bound_sample_lights_per_s(double flops_per_sample_light, double bytes_per_sample_light,
                                   bool double_math) const;
};

Roofline measure_roofline(Context& context, int repetitions, int warmup, Progress& progress);
// The progress steps measure_roofline takes.
std::size_t roofline_steps(int repetitions, int warmup);

}  // namespace clshade::bench
