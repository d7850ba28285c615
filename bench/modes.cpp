#include <algorithm>
#include <functional>
#include <string_view>

#include "clshade/shader.hpp"
#include "cost_model.hpp"
#include "measure.hpp"
#include "opencl_util.hpp"

namespace clshade::bench {
namespace {

// Enough samples for every kernel of the program to run, few enough to cost nothing: the
// build-time measurements shade this many.
constexpr std::size_t kBuildProbeSamples = 1024;

std::uint64_t hash_bytes(const void* p, std::size_t n) {
  return std::hash<std::string_view>{}(std::string_view(static_cast<const char*>(p), n));
}

class ClshadeMeasurement : public Measurement {
 public:
  ClshadeMeasurement(Context& context, const Workload& w, const Mode& mode, KernelShape shape)
      : w_(w), shader_(context) {
    primary_ = shape == KernelShape::Auto;
    dbl_ = mode.precision == Precision::Reference;
    options_.precision = mode.precision;
    options_.shape = shape;
    options_.half_storage = mode.half_storage;
    r_.kind = "clshade";
    r_.precision = mode.name;
    r_.double_math = dbl_;
    r_.name = "clshade " + mode.name;
    if (!primary_) r_.name += std::string(" ") + to_string(shape) + "-shape";
    r_.samples_timed = w.samples.count;
    r_.bytes_per_sample = bytes_per_sample(dbl_                ? Storage::FloatInDoubleOut
                                           : mode.half_storage ? Storage::Half
                                                               : Storage::Float);
  }

  std::string name() const override { return r_.name; }

  void prepare() override {
    const std::size_t n_probe = std::min(w_.samples.count, kBuildProbeSamples);
    std::vector<float> probe_f(3 * n_probe);
    std::vector<double> probe_d(3 * n_probe);
    Outputs probe;
    probe.size = n_probe;
    if (dbl_)
      probe.rgb_double = probe_d.data();
    else
      probe.rgb = probe_f.data();
    const Samples probe_samples = w_.samples.view(0, n_probe);

    if (primary_) {
      ShadeOptions cold = options_;
      cold.build_nonce = random_nonce();
      r_.build_seconds_cold = shader_.shade(w_.scene, probe_samples, probe, cold).build_seconds;
    }
    const ShadeStats first = shader_.shade(w_.scene, probe_samples, probe, options_);
    r_.vector_width = first.vector_width;
    r_.shape = first.vector_width > 1 ? "vector" : "scalar";
    if (primary_ && first.build_seconds == 0.0) {
      r_.notes.push_back(
          "the build_nonce build produced the same program as the default one (build_nonce not "
          "implemented?): build_seconds_cold may be a cache hit");
    }
    if (primary_) {
      // What a new process pays: the program is in PoCL's on-disk cache, not in the Context.
      Context fresh(w_.device);
      Shader fresh_shader(fresh);
      r_.build_seconds_warm =
          fresh_shader.shade(w_.scene, probe_samples, probe, options_).build_seconds;
    }
  }

  void run(bool timed, bool last) override {
    const std::size_t n = w_.samples.count;
    Outputs out;
    out.size = n;
    std::vector<float>& f = w_.outputs.rgb_float;
    std::vector<double>& d = w_.outputs.rgb_double;
    if (dbl_) {
      d.resize(std::max(d.size(), 3 * n));
      out.rgb_double = d.data();
    } else {
      f.resize(std::max(f.size(), 3 * n));
      out.rgb = f.data();
    }
    const ShadeStats s = shader_.shade(w_.scene, w_.samples.view(), out, options_);
    if (timed) {
      kernel_.push_back(s.kernel_seconds);
      total_.push_back(s.total_seconds);
    }
    if (!last) return;
    r_.accuracy = dbl_ ? w_.checker.compare(d.data(), 3 * n) : w_.checker.compare(f.data(), 3 * n);
    r_.accuracy_samples = n;
    r_.output_hash = dbl_ ? hash_bytes(d.data(), 3 * n * sizeof(double))
                          : hash_bytes(f.data(), 3 * n * sizeof(float));
  }

  Result result() const override {
    Result r = r_;
    if (!kernel_.empty()) {
      r.kernel = Summary::of(kernel_);
      r.end_to_end = Summary::of(total_);
    }
    return r;
  }

 private:
  const Workload& w_;
  Shader shader_;
  ShadeOptions options_;
  bool primary_ = false;
  bool dbl_ = false;
  Result r_;
  std::vector<double> kernel_, total_;
};

}  // namespace

std::unique_ptr<Measurement> make_clshade_measurement(Context& context, const Workload& w,
                                                      const Mode& mode, KernelShape shape) {
  return std::make_unique<ClshadeMeasurement>(context, w, mode, shape);
}

std::string picked_shape(const Measurement& m) { return m.result().shape; }

}  // namespace clshade::bench
