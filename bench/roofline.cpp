#include "roofline.hpp"

#include <algorithm>
#include <string>

#include "clshade/context.hpp"
#include "opencl_util.hpp"

namespace clshade::bench {
namespace {

// Must match roofline.cl: 16 independent chains per work-item.
constexpr int kChains = 16;
// Long enough per run that launch overhead and timer resolution vanish.
constexpr double kTargetSeconds = 0.1;
// Per array; with source and destination that is twice the L3 a 2-core slice of a server part
// has, so the copy streams from memory.
constexpr std::size_t kStreamBytes = std::size_t{256} << 20;

struct FmaKernel {
  const char* name;
  const char* kernel;
  const char* options;
  int lanes;
  bool fp64;
};

template <typename Real>
double time_fma(const ClHandles& cl, cl::Kernel& k, cl::Buffer& out, std::size_t global,
                int iterations) {
  k.setArg(0, out);
  k.setArg(1, static_cast<cl_int>(iterations));
  k.setArg(2, static_cast<Real>(0.999));
  k.setArg(3, static_cast<Real>(0.001));
  cl::Event e;
  cl::CommandQueue queue = cl.queue;
  queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), cl::NDRange(8), nullptr, &e);
  e.wait();
  return event_seconds(e);
}

template <typename Real>
Result measure_fma(const ClHandles& cl, const DeviceInfo& info, const FmaKernel& spec, int reps,
                   int warmup, Progress& progress) {
  Result r;
  r.name = spec.name;
  r.kind = "roofline";
  r.precision = spec.fp64 ? "double" : "float";
  r.double_math = spec.fp64;
  progress.step(std::string("build ") + spec.kernel);
  double build = 0.0;
  cl::Program program = build_program(cl, bench_kernel_source("roofline.cl"), spec.options, &build);
  cl::Kernel k(program, spec.kernel);
  // Eight work-items per group and 16 groups per compute unit keep every core busy and
  // balanced; each work-item already fills the SIMD width with its vector type.
  const std::size_t global = std::max(1u, info.compute_units) * 16 * 8;
  cl::Buffer out(cl.context, CL_MEM_WRITE_ONLY, global * spec.lanes * sizeof(Real));

  progress.step(std::string("calibrate ") + spec.kernel);
  // PoCL compiles the work-group function at the first launch: keep that out of the calibration.
  time_fma<Real>(cl, k, out, global, 1);
  int iterations = 256;
  const double t = time_fma<Real>(cl, k, out, global, iterations);
  iterations = static_cast<int>(
      std::clamp(iterations * kTargetSeconds / std::max(t, 1e-6), 64.0, 4194304.0));
  const double flops = 2.0 * kChains * spec.lanes * static_cast<double>(global) * iterations;

  std::vector<double> times;
  for (int i = 0; i < warmup + reps; ++i) {
    progress.step(std::string(spec.kernel) + (i < warmup ? " warm-up" : " run"));
    const double s = time_fma<Real>(cl, k, out, global, iterations);
    if (i >= warmup) times.push_back(s);
  }
  r.kernel = Summary::of(times);
  r.gflops_per_s = flops / r.kernel->median * 1e-9;
  r.build_seconds_cold = build;
  r.notes.push_back(std::to_string(global) + " work-items x " + std::to_string(iterations) +
                    " iterations x " + std::to_string(kChains) + " chains x " +
                    std::to_string(spec.lanes) + " lanes; 2 flops per FMA lane");
  return r;
}

Result measure_stream(const ClHandles& cl, const DeviceInfo& info, int reps, int warmup,
                      Progress& progress) {
  Result r;
  r.kind = "roofline";
  r.precision = "float";
  progress.step("build stream_copy_float4");
  double build = 0.0;
  cl::Program program =
      build_program(cl, bench_kernel_source("roofline.cl"), "-cl-std=CL1.2", &build);
  cl::Kernel k(program, "stream_copy_float4");
  std::size_t bytes = kStreamBytes;
  if (info.max_alloc_bytes > 0) bytes = std::min(bytes, info.max_alloc_bytes / 2);
  bytes -= bytes % 4096;
  r.name = "roofline stream copy (float4, 2 x " + std::to_string(bytes >> 20) + " MiB)";
  cl::Buffer in(cl.context, CL_MEM_READ_ONLY, bytes);
  cl::Buffer out(cl.context, CL_MEM_WRITE_ONLY, bytes);
  cl::CommandQueue queue = cl.queue;
  // Touch every page first, so that no timed run pays for page faults.
  queue.enqueueFillBuffer(in, 1.0f, 0, bytes);
  queue.enqueueFillBuffer(out, 0.0f, 0, bytes);
  queue.finish();
  k.setArg(0, in);
  k.setArg(1, out);
  std::vector<double> times;
  for (int i = 0; i < warmup + reps; ++i) {
    progress.step(std::string("stream copy") + (i < warmup ? " warm-up" : " run"));
    cl::Event e;
    queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(bytes / 16), cl::NullRange, nullptr,
                               &e);
    e.wait();
    if (i >= warmup) times.push_back(event_seconds(e));
  }
  r.kernel = Summary::of(times);
  r.gbytes_per_s = 2.0 * static_cast<double>(bytes) / r.kernel->median * 1e-9;
  r.build_seconds_cold = build;
  r.notes.push_back(
      "bytes = 2 x array size per copy (read + write, STREAM's convention; write-allocate "
      "traffic not counted)");
  return r;
}

}  // namespace

double Roofline::bound_sample_lights_per_s(double flops_per_sample_light,
                                           double bytes_per_sample_light, bool double_math) const {
  const double peak = double_math ? fp64_flops_per_s : fp32_flops_per_s;
  double seconds = 0.0;  // per sample-light at the ceilings
  if (peak > 0.0) seconds = std::max(seconds, flops_per_sample_light / peak);
  if (stream_bytes_per_s > 0.0)
    seconds = std::max(seconds, bytes_per_sample_light / stream_bytes_per_s);
  return seconds > 0.0 ? 1.0 / seconds : 0.0;
}

std::size_t roofline_steps(int repetitions, int warmup) {
  const std::size_t runs = static_cast<std::size_t>(repetitions + warmup);
  return 3 * (runs + 1) + 2;  // per kernel a build and its runs, plus two calibrations
}

Roofline measure_roofline(Context& context, int repetitions, int warmup, Progress& progress) {
  Roofline roof;
  const ClHandles cl = cl_handles(context);
  const DeviceInfo& info = context.device();
  cl_checked([&] {
    const FmaKernel fp32{"roofline fp32 FMA (float16, 16 chains)", "fma_float16", "-cl-std=CL1.2",
                         16, false};
    roof.rows.push_back(measure_fma<cl_float>(cl, info, fp32, repetitions, warmup, progress));
    roof.fp32_flops_per_s = *roof.rows.back().gflops_per_s * 1e9;
    if (info.has_fp64) {
      const FmaKernel fp64{"roofline fp64 FMA (double8, 16 chains)", "fma_double8",
                           "-cl-std=CL1.2 -DROOFLINE_FP64", 8, true};
      roof.rows.push_back(measure_fma<cl_double>(cl, info, fp64, repetitions, warmup, progress));
      roof.fp64_flops_per_s = *roof.rows.back().gflops_per_s * 1e9;
    }
    roof.rows.push_back(measure_stream(cl, info, repetitions, warmup, progress));
    roof.stream_bytes_per_s = *roof.rows.back().gbytes_per_s * 1e9;
  });
  return roof;
}

}  // namespace clshade::bench
