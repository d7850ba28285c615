#include <algorithm>
#include <functional>
#include <string_view>

#include "clshade/shader.hpp"
#include "cost_model.hpp"
#include "cull_compare.hpp"
#include "measure.hpp"
#include "opencl_util.hpp"

namespace clshade::bench {

double kernel_seconds(const ShadeStats& stats) {
  if (!stats.kernel_seconds)
    throw Error("the device reported no kernel time (its queue cannot profile)");
  return *stats.kernel_seconds;
}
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
    // The scene's own kernel in every call, built before the timed runs (no background build).
    options_.specialise = Specialise::Always;
    options_.half_storage = mode.half_storage;
    if (w.cull_threshold) {
      unculled_options_ = options_;
      options_.cull_threshold = *w.cull_threshold;
      options_.cull_tile_size = w.cull_tile_size;
      exponent_ = largest_exponent(w.scene);
    }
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
    if (dbl_)
      probe.rgb_double = probe_d;
    else
      probe.rgb = probe_f;
    const Samples probe_samples = w_.samples.view(0, n_probe);

    if (primary_) {
      ShadeOptions cold = options_;
      cold.build_nonce = random_nonce();
      r_.build_seconds_cold = shader_.shade(w_.scene, probe_samples, probe, cold).build_seconds;
    }
    const ShadeStats first = shader_.shade(w_.scene, probe_samples, probe, options_);
    if (unculled_options_) shader_.shade(w_.scene, probe_samples, probe, *unculled_options_);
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
    Outputs out = outputs(w_.outputs.rgb_float, w_.outputs.rgb_double);
    ShadeStats s;
    if (!unculled_options_) {
      s = shader_.shade(w_.scene, w_.samples.view(), out, options_);
    } else {
      // Alternately first and second, so that neither always finds the caches the other left.
      const Outputs uout = outputs(w_.outputs.unculled_float, w_.outputs.unculled_double);
      ShadeStats u;
      if (rounds_++ % 2 == 0) {
        s = shader_.shade(w_.scene, w_.samples.view(), out, options_);
        u = shader_.shade(w_.scene, w_.samples.view(), uout, *unculled_options_);
      } else {
        u = shader_.shade(w_.scene, w_.samples.view(), uout, *unculled_options_);
        s = shader_.shade(w_.scene, w_.samples.view(), out, options_);
      }
      if (timed) {
        cull_.push_back(s.cull_seconds);
        unculled_kernel_.push_back(kernel_seconds(u));
        unculled_total_.push_back(u.total_seconds);
      }
      CullFigures& c = r_.cull.emplace();
      c.threshold = options_.cull_threshold;
      c.tiles = s.tiles;
      c.mean_lights = s.mean_lights;
      c.bound = s.cull_bound;
      c.unculled_mean_lights = u.mean_lights;
      if (last) {
        const std::size_t values = 3 * n;
        c.diff = dbl_ ? compare_culled(out.rgb_double.data, uout.rgb_double.data, values,
                                       c.threshold, options_.precision, false, exponent_)
                      : compare_culled(out.rgb.data, uout.rgb.data, values, c.threshold,
                                       options_.precision, options_.half_storage, exponent_);
      }
    }
    if (timed) {
      kernel_.push_back(kernel_seconds(s));
      total_.push_back(s.total_seconds);
    }
    if (!last) return;
    const std::vector<float>& f = w_.outputs.rgb_float;
    const std::vector<double>& d = w_.outputs.rgb_double;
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
    if (r.cull && !cull_.empty()) {
      r.cull->cull_seconds = Summary::of(cull_);
      r.cull->unculled_kernel = Summary::of(unculled_kernel_);
      r.cull->unculled_end_to_end = Summary::of(unculled_total_);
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
  // --cull-threshold: the unculled options and runs beside the culled ones.
  std::optional<ShadeOptions> unculled_options_;
  double exponent_ = 0.0;
  std::size_t rounds_ = 0;
  std::vector<double> cull_, unculled_kernel_, unculled_total_;

  // Output arrays of the mode's type over the whole sample set, in `f` or `d`.
  Outputs outputs(std::vector<float>& f, std::vector<double>& d) const {
    const std::size_t n = w_.samples.count;
    Outputs out;
    if (dbl_) {
      d.resize(std::max(d.size(), 3 * n));
      out.rgb_double = d;
    } else {
      f.resize(std::max(f.size(), 3 * n));
      out.rgb = f;
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Measurement> make_clshade_measurement(Context& context, const Workload& w,
                                                      const Mode& mode, KernelShape shape) {
  return std::make_unique<ClshadeMeasurement>(context, w, mode, shape);
}

std::string picked_shape(const Measurement& m) { return m.result().shape; }

}  // namespace clshade::bench
