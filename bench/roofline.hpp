// The device's ceilings, from the bench's own micro-kernels (roofline.cl), with event timing.
// They run as measurements in the same rounds as everything else, so the ceilings are measured
// under the same load as the kernels they bound.
#pragma once

#include <memory>
#include <vector>

#include "clshade/context.hpp"
#include "measure.hpp"
#include "report.hpp"

namespace clshade::bench {

struct Roofline {
  // Rates from the median run, like every other figure of the bench; 0 where not measured.
  double fp32_flops_per_s = 0.0;
  double fp64_flops_per_s = 0.0;
  double stream_bytes_per_s = 0.0;

  // The throughput in sample-lights/s that a kernel doing `flops` and moving `bytes` per
  // sample-light cannot exceed on this device: the lower of the compute and bandwidth bounds.
  double bound_sample_lights_per_s(double flops_per_sample_light, double bytes_per_sample_light,
                                   bool double_math) const;
};

// The fp32 and (with cl_khr_fp64) fp64 FMA rates and the streaming copy.
std::vector<std::unique_ptr<Measurement>> make_roofline_measurements(Context& context);
// The ceilings from the finished roofline rows (kind "roofline").
Roofline roofline_from(const std::vector<Result>& rows);
// The roofline as the JSON header states it (rates in G/s, and the bound's formula).
nlohmann::ordered_json roofline_json(const Roofline& roof);

// Fills the rates and the roofline percentage from the median kernel time.
void derive_rates(Result& r, std::size_t samples, unsigned lights, double flops_per_sample,
                  double flops_per_sample_light, const Roofline& roofline);

}  // namespace clshade::bench
