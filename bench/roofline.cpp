#include "roofline.hpp"

#include <algorithm>
#include <string>

#include "opencl_util.hpp"

namespace clshade::bench {
namespace {

// Long enough per run that launch overhead and timer resolution vanish.
constexpr double kTargetSeconds = 0.1;
// Per array; with source and destination that is more than the L3 this machine reports, so
// the copy streams from memory.
constexpr std::size_t kStreamBytes = std::size_t{256} << 20;

const char* const kFp32Prefix = "roofline fp32 FMA";
const char* const kFp64Prefix = "roofline fp64 FMA";

// The chains and vector width that fill the device's vector registers without spilling: the
// native width, and as many chains as the registers hold with four to spare for the constants
// (16 registers below AVX-512's native width of 16 floats, 32 from it on). On AVX2 that is
// float8 x 12 chains; 16 chains of float16 needed 32 registers there and spilled.
struct ChainShape {
  int lanes, chains;
};
ChainShape chain_shape(const DeviceInfo& dev, bool fp64) {
  int native = static_cast<int>(std::max(dev.native_vector_width_float, 1u));
  native = std::clamp(native, 4, 16);
  const int registers = native >= 16 ? 32 : 16;
  const int lanes = fp64 ? std::max(2, native / 2) : native;
  return ChainShape{lanes, registers - 4};
}

// Roofline rows need no accuracy and no sample count; they carry their own rate.
class RooflineMeasurement : public Measurement {
 public:
  explicit RooflineMeasurement(Context& context) : cl_(cl_handles(context)) {
    r_.kind = "roofline";
    r_.precision = "float";
  }
  std::string name() const override { return r_.name; }
  void run(bool timed, bool) override {
    const double s = cl_checked([&] { return time_once(); });
    if (timed) times_.push_back(s);
  }
  Result result() const override {
    Result r = r_;
    if (times_.empty()) return r;
    r.kernel = Summary::of(times_);
    if (flops_ > 0) r.gflops_per_s = flops_ / r.kernel->median * 1e-9;
    if (bytes_ > 0) r.gbytes_per_s = bytes_ / r.kernel->median * 1e-9;
    return r;
  }

 protected:
  virtual double time_once() = 0;
  double enqueue(cl::Kernel& k, std::size_t global, const cl::NDRange& local) {
    cl::Event e;
    cl_.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), local, nullptr, &e);
    e.wait();
    return event_seconds(e);
  }

  ClHandles cl_;
  Result r_;
  double flops_ = 0.0, bytes_ = 0.0;  // per run

 private:
  std::vector<double> times_;
};

template <typename Real>
class FmaMeasurement : public RooflineMeasurement {
 public:
  FmaMeasurement(Context& context, const ChainShape& shape)
      : RooflineMeasurement(context), shape_(shape) {
    const bool fp64 = sizeof(Real) == 8;
    const std::string type = std::string(fp64 ? "double" : "float") + std::to_string(shape.lanes);
    r_.name = std::string(fp64 ? kFp64Prefix : kFp32Prefix) + " (" + type + ", " +
              std::to_string(shape.chains) + " chains)";
    r_.precision = fp64 ? "double" : "float";
    r_.double_math = fp64;
    options_ = "-cl-std=CL1.2 -DROOFLINE_REAL=" + std::string(fp64 ? "double" : "float") +
               " -DROOFLINE_REALV=" + type + " -DROOFLINE_CHAINS=" + std::to_string(shape.chains);
    if (fp64) options_ += " -DROOFLINE_FP64";
    // Eight work-items per group and 16 groups per compute unit keep every core busy and
    // balanced; each work-item already fills the SIMD width with its vector type.
    global_ = std::max(1u, context.device().compute_units) * 16 * 8;
  }

  void prepare() override {
    cl_checked([&] {
      double build = 0.0;
      program_ = build_program(cl_, bench_kernel_source("roofline.cl"), options_.c_str(), &build);
      r_.build_seconds_cold = build;
      kernel_ = cl::Kernel(program_, "fma_chains");
      out_ = cl::Buffer(cl_.context, CL_MEM_WRITE_ONLY, global_ * shape_.lanes * sizeof(Real));
      // PoCL compiles the work-group function at the first launch: keep that out of the
      // calibration.
      iterations_ = 1;
      time_once();
      iterations_ = 256;
      const double t = time_once();
      iterations_ = static_cast<int>(
          std::clamp(iterations_ * kTargetSeconds / std::max(t, 1e-6), 64.0, 4194304.0));
    });
    flops_ = 2.0 * shape_.chains * shape_.lanes * static_cast<double>(global_) * iterations_;
    r_.notes.push_back(std::to_string(global_) + " work-items x " + std::to_string(iterations_) +
                       " iterations x " + std::to_string(shape_.chains) + " chains x " +
                       std::to_string(shape_.lanes) +
                       " lanes; 2 flops per FMA lane; chains and width chosen to fill the "
                       "device's vector registers without spilling");
  }

 private:
  double time_once() override {
    kernel_.setArg(0, out_);
    kernel_.setArg(1, static_cast<cl_int>(iterations_));
    kernel_.setArg(2, static_cast<Real>(0.999));
    kernel_.setArg(3, static_cast<Real>(0.001));
    return enqueue(kernel_, global_, cl::NDRange(8));
  }

  ChainShape shape_;
  std::string options_;
  std::size_t global_;
  int iterations_ = 1;
  cl::Program program_;
  cl::Kernel kernel_;
  cl::Buffer out_;
};

class StreamMeasurement : public RooflineMeasurement {
 public:
  explicit StreamMeasurement(Context& context) : RooflineMeasurement(context) {
    size_ = kStreamBytes;
    const std::size_t max_alloc = context.device().max_alloc_bytes;
    if (max_alloc > 0) size_ = std::min(size_, max_alloc / 2);
    size_ -= size_ % 4096;
    r_.name = "roofline stream copy (float4, 2 x " + std::to_string(size_ >> 20) + " MiB)";
    r_.notes.push_back(
        "bytes = 2 x array size per copy (read + write, STREAM's convention; write-allocate "
        "traffic not counted)");
    bytes_ = 2.0 * static_cast<double>(size_);
  }

  void prepare() override {
    cl_checked([&] {
      double build = 0.0;
      program_ = build_program(cl_, bench_kernel_source("roofline.cl"), "-cl-std=CL1.2", &build);
      r_.build_seconds_cold = build;
      kernel_ = cl::Kernel(program_, "stream_copy_float4");
      in_ = cl::Buffer(cl_.context, CL_MEM_READ_ONLY, size_);
      out_ = cl::Buffer(cl_.context, CL_MEM_WRITE_ONLY, size_);
      // Touch every page first, so that no timed run pays for page faults.
      cl_.queue.enqueueFillBuffer(in_, 1.0f, 0, size_);
      cl_.queue.enqueueFillBuffer(out_, 0.0f, 0, size_);
      cl_.queue.finish();
      kernel_.setArg(0, in_);
      kernel_.setArg(1, out_);
    });
  }

 private:
  double time_once() override { return enqueue(kernel_, size_ / 16, cl::NullRange); }

  std::size_t size_;
  cl::Program program_;
  cl::Kernel kernel_;
  cl::Buffer in_, out_;
};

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

std::vector<std::unique_ptr<Measurement>> make_roofline_measurements(Context& context) {
  std::vector<std::unique_ptr<Measurement>> out;
  const DeviceInfo& dev = context.device();
  out.push_back(std::make_unique<FmaMeasurement<cl_float>>(context, chain_shape(dev, false)));
  if (dev.has_fp64)
    out.push_back(std::make_unique<FmaMeasurement<cl_double>>(context, chain_shape(dev, true)));
  out.push_back(std::make_unique<StreamMeasurement>(context));
  return out;
}

Roofline roofline_from(const std::vector<Result>& rows) {
  Roofline roof;
  for (const Result& r : rows) {
    if (r.kind != "roofline" || !r.error.empty()) continue;
    if (r.name.rfind(kFp32Prefix, 0) == 0 && r.gflops_per_s)
      roof.fp32_flops_per_s = *r.gflops_per_s * 1e9;
    if (r.name.rfind(kFp64Prefix, 0) == 0 && r.gflops_per_s)
      roof.fp64_flops_per_s = *r.gflops_per_s * 1e9;
    if (r.gbytes_per_s) roof.stream_bytes_per_s = *r.gbytes_per_s * 1e9;
  }
  return roof;
}

void derive_rates(Result& r, std::size_t samples, unsigned lights, double flops_per_sample,
                  double flops_per_sample_light, const Roofline& roofline) {
  if (!r.kernel || r.kernel->median <= 0.0 || lights == 0) return;
  const double t = r.kernel->median;
  const double n = static_cast<double>(samples);
  r.sample_lights_per_s = n * lights / t;
  r.gbytes_per_s = n * r.bytes_per_sample / t * 1e-9;
  r.gflops_per_s = n * (flops_per_sample + lights * flops_per_sample_light) / t * 1e-9;
  const double bound =
      roofline.bound_sample_lights_per_s(flops_per_sample_light + flops_per_sample / lights,
                                         r.bytes_per_sample / lights, r.double_math);
  if (bound > 0.0) r.percent_of_roofline = 100.0 * *r.sample_lights_per_s / bound;
}

nlohmann::ordered_json roofline_json(const Roofline& roof) {
  return {
      {"fp32_gflops_per_s", roof.fp32_flops_per_s * 1e-9},
      {"fp64_gflops_per_s", roof.fp64_flops_per_s * 1e-9},
      {"stream_gbytes_per_s", roof.stream_bytes_per_s * 1e-9},
      {"bound", "min(peak FMA rate / flops, streaming bandwidth / bytes); rates from median runs"}};
}

}  // namespace clshade::bench
