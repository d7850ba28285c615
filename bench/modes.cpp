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

}  // namespace

std::size_t mode_steps(int repetitions, int warmup) {
  const std::size_t runs = static_cast<std::size_t>(repetitions + warmup);
  return (4 + runs) + (2 + runs);
}

Result run_clshade_mode(Context& context, const Workload& w, const Mode& mode, KernelShape shape,
                        std::uint64_t* output_hash) {
  const bool primary = shape == KernelShape::Auto;
  const std::size_t n = w.samples.count;
  const bool dbl = mode.precision == Precision::Reference;
  Result r;
  r.kind = "clshade";
  r.precision = mode.name;
  r.double_math = dbl;
  r.name = "clshade " + mode.name;
  if (!primary) r.name += std::string(" ") + to_string(shape) + "-shape";
  r.samples_timed = n;
  r.bytes_per_sample = bytes_per_sample(dbl                 ? Storage::FloatInDoubleOut
                                        : mode.half_storage ? Storage::Half
                                                            : Storage::Float);
  ShadeOptions so;
  so.precision = mode.precision;
  so.shape = shape;
  so.half_storage = mode.half_storage;

  std::vector<float> out_f;
  std::vector<double> out_d;
  Outputs out;
  out.size = n;
  if (dbl) {
    out_d.resize(3 * n);
    out.rgb_double = out_d.data();
  } else {
    out_f.resize(3 * n);
    out.rgb = out_f.data();
  }
  const std::size_t n_probe = std::min(n, kBuildProbeSamples);
  std::vector<float> probe_f(3 * n_probe);
  std::vector<double> probe_d(3 * n_probe);
  Outputs probe;
  probe.size = n_probe;
  if (dbl)
    probe.rgb_double = probe_d.data();
  else
    probe.rgb = probe_f.data();
  const Samples probe_samples = w.samples.view(0, n_probe);

  Shader shader(context);
  if (primary) {
    w.progress.step(r.name + ": cold build");
    ShadeOptions cold = so;
    cold.build_nonce = random_nonce();
    r.build_seconds_cold = shader.shade(w.scene, probe_samples, probe, cold).build_seconds;
  }
  // Builds the program the timed runs use, so that no warm-up count can let a build into them.
  w.progress.step(r.name + ": build");
  const ShadeStats first = shader.shade(w.scene, probe_samples, probe, so);
  if (primary && first.build_seconds == 0.0) {
    r.notes.push_back(
        "the build_nonce build produced the same program as the default one (build_nonce not "
        "implemented?): build_seconds_cold may be a cache hit");
  }

  std::vector<double> kernel, total;
  unsigned width = 1;
  for (int i = 0; i < w.warmup + w.repetitions; ++i) {
    w.progress.step(r.name + (i < w.warmup ? ": warm-up" : ": run"));
    const ShadeStats s = shader.shade(w.scene, w.samples.view(), out, so);
    width = s.vector_width;
    if (i < w.warmup) continue;
    kernel.push_back(s.kernel_seconds);
    total.push_back(s.total_seconds);
  }
  r.kernel = Summary::of(kernel);
  r.end_to_end = Summary::of(total);
  r.shape = width > 1 ? "vector" : "scalar";
  r.vector_width = width;

  w.progress.step(r.name + ": accuracy");
  r.accuracy =
      dbl ? w.checker.compare(out_d.data(), 3 * n) : w.checker.compare(out_f.data(), 3 * n);
  r.accuracy_samples = n;
  if (output_hash) {
    *output_hash = dbl ? hash_bytes(out_d.data(), out_d.size() * sizeof(double))
                       : hash_bytes(out_f.data(), out_f.size() * sizeof(float));
  }

  if (primary) {
    // A new process pays this: the program is in PoCL's on-disk cache, not in the Context.
    w.progress.step(r.name + ": warm build");
    Context fresh(w.device);
    Shader fresh_shader(fresh);
    r.build_seconds_warm = fresh_shader.shade(w.scene, probe_samples, probe, so).build_seconds;
  }
  return r;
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

}  // namespace clshade::bench
