// The peers as measurements: every one runs on the bench's samples and is timed and checked
// the same way as clshade's modes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "../cost_model.hpp"
#include "../measure.hpp"
#include "clshade/reference.hpp"
#include "peers.hpp"

namespace clshade::bench {

const char* const kScalarReferencePeer = "scalar reference (double, 1 thread)";

namespace {

struct RunTimes {
  double kernel;
  double end_to_end;
};

PlanarSamples planar(const BenchSamples& s, std::size_t n) {
  return PlanarSamples{n,           s.px.data(), s.py.data(), s.pz.data(),
                       s.nx.data(), s.ny.data(), s.nz.data()};
}

// A peer shading the first `n` samples into the shared float or double outputs; times are
// scaled to the full sample count.
class PeerMeasurement : public Measurement {
 public:
  using RunFn = std::function<RunTimes(float* rgb, double* rgb_double)>;

  PeerMeasurement(const Workload& w, Result r, std::size_t n, bool double_output, RunFn run)
      : w_(w), r_(std::move(r)), n_(n), double_output_(double_output), run_(std::move(run)) {
    r_.kind = "peer";
    r_.samples_timed = n;
    r_.time_scale = static_cast<double>(w.samples.count) / static_cast<double>(n);
    if (n < w.samples.count) {
      r_.notes.push_back("timed on the first " + std::to_string(n) + " of " +
                         std::to_string(w.samples.count) +
                         " samples (i.i.d., so representative); times scaled to the full "
                         "count, errors over the subset");
    }
  }

  std::string name() const override { return r_.name; }

  void run(bool timed, bool last) override {
    std::vector<float>& f = w_.outputs.rgb_float;
    std::vector<double>& d = w_.outputs.rgb_double;
    if (double_output_)
      d.resize(std::max(d.size(), 3 * n_));
    else
      f.resize(std::max(f.size(), 3 * n_));
    const RunTimes t = run_(f.data(), d.data());
    if (timed) {
      kernel_.push_back(t.kernel);
      total_.push_back(t.end_to_end);
    }
    if (!last) return;
    r_.accuracy = double_output_ ? w_.checker.compare(d.data(), 3 * n_)
                                 : w_.checker.compare(f.data(), 3 * n_);
    r_.accuracy_samples = n_;
  }

  Result result() const override {
    Result r = r_;
    if (!kernel_.empty()) {
      r.kernel = Summary::of(kernel_).scaled(r.time_scale);
      r.end_to_end = Summary::of(total_).scaled(r.time_scale);
    }
    return r;
  }

 protected:
  const Workload& w_;
  Result r_;

 private:
  std::size_t n_;
  bool double_output_;
  RunFn run_;
  std::vector<double> kernel_, total_;
};

// The naive kernel builds in prepare(), so that the builds are timed apart from the runs.
class NaivePeerMeasurement : public PeerMeasurement {
 public:
  NaivePeerMeasurement(Context& context, const Workload& w, Result r, std::size_t n)
      : PeerMeasurement(w, std::move(r), n, false,
                        [this, n](float* rgb, double*) {
                          const NaiveKernel::Timing t =
                              naive_->run(w_.scene, planar(w_.samples, n), rgb);
                          return RunTimes{t.kernel_seconds, t.end_to_end_seconds};
                        }),
        context_(context) {}

  void prepare() override {
    naive_ = std::make_unique<NaiveKernel>(context_);
    r_.build_seconds_cold = naive_->build_seconds_cold();
    r_.build_seconds_warm = naive_->build_seconds_warm();
  }

 private:
  Context& context_;
  std::unique_ptr<NaiveKernel> naive_;
};

template <typename F>
RunTimes wall(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = seconds_since(t0);
  return {s, s};
}

// A peer row that cannot be measured in this build or for this scene (not built, not
// applicable, its runtime missing): "skipped: ..." in its error, which is not a failure of the
// run.
class SkippedMeasurement : public Measurement {
 public:
  SkippedMeasurement(Result r, std::string why) : r_(std::move(r)) {
    r_.kind = "peer";
    r_.error = "skipped: " + why;
  }
  std::string name() const override { return r_.name; }
  void run(bool, bool) override {}
  Result result() const override { return r_; }

 private:
  Result r_;
};

// Halide's rows: the pipeline is defined and JIT-compiled in prepare(), outside the timed runs.
#ifdef CLSHADE_BENCH_HAVE_HALIDE
class HalideMeasurement : public PeerMeasurement {
 public:
  HalideMeasurement(const Workload& w, Result r, std::size_t n, std::shared_ptr<HostScene> host,
                    HalidePeer::Power power)
      : PeerMeasurement(w, std::move(r), n, false,
                        [this, n](float* rgb, double*) {
                          return wall([&] { peer_->run(planar(w_.samples, n), rgb); });
                        }),
        host_(std::move(host)),
        n_(n),
        power_(power) {}

  void prepare() override {
    const auto t0 = std::chrono::steady_clock::now();
    peer_ = make_halide_peer(*host_, n_, power_);
    r_.build_seconds_cold = seconds_since(t0);
    r_.notes.push_back("JIT target " + peer_->target());
  }

 private:
  std::shared_ptr<HostScene> host_;
  std::size_t n_;
  HalidePeer::Power power_;
  std::unique_ptr<HalidePeer> peer_;
};
#endif

void add_halide_peers(std::vector<std::unique_ptr<Measurement>>& out, const Workload& w,
                      const std::shared_ptr<HostScene>& host) {
  struct Variant {
    const char* name;
    HalidePeer::Power power;
    const char* what;
  };
  const Variant variants[] = {
      {"Halide pow", HalidePeer::Power::Pow,
       "specular x^n as Halide::pow(x, n) with n a runtime Param<float>: any shininess"},
      {"Halide squaring", HalidePeer::Power::Squaring,
       "specular x^n by repeated squaring unrolled at pipeline definition (integer n only)"},
      {"Halide fast_pow", HalidePeer::Power::FastPow,
       "specular x^n and spot cones with Halide::fast_pow, its approximation (about 5 bits "
       "short of float)"},
  };
  for (const Variant& v : variants) {
    Result r;
    r.name = v.name;
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
#ifdef CLSHADE_BENCH_HAVE_HALIDE
    if (!HalidePeer::applicable(v.power, host->shininess)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", host->shininess);
      out.push_back(std::make_unique<SkippedMeasurement>(
          r, std::string("not applicable: shininess ") + buf +
                 " is not an integer, and repeated squaring needs one (see Halide pow)"));
      continue;
    }
    r.notes.push_back(std::string("bench/peers/halide_peer.cpp, Halide JIT: ") + v.what);
    r.notes.push_back(
        "lights as a runtime table, one RDom per light type; blocks of 512 samples over "
        "Halide's thread pool (" +
        std::to_string(halide_threads()) +
        " threads: its default of one per core, HL_NUM_THREADS unset), lights outer, "
        "samples in vectors of twice the natural width");
    if (v.power != HalidePeer::Power::FastPow)
      r.notes.push_back("spot cones use Halide::pow: their exponents are per-light runtime data");
    r.notes.push_back(
        "build = pipeline definition + compile_jit, cold only: Halide's JIT keeps no cache "
        "between processes");
    // Fast enough to run on every sample, like the OpenMP peer.
    out.push_back(std::make_unique<HalideMeasurement>(w, r, w.samples.count, host, v.power));
#else
    (void)w;
    (void)host;
    (void)v.power;
    (void)v.what;
    out.push_back(std::make_unique<SkippedMeasurement>(
        r,
        "Halide not found at build time (install libhalide14-0-dev, e.g. with "
        "scripts/install-deps.sh, and reconfigure)"));
#endif
  }
}

// A Dr.Jit row. Each bench round runs the script once (one untimed evaluation that loads the
// kernel from Dr.Jit's disk cache, then one timed), so the rounds interleave with the other
// rows' and share their load drift; prepare() runs it once before the rounds to compile.
class DrJitMeasurement : public Measurement {
 public:
  DrJitMeasurement(const Workload& w, Result r, std::shared_ptr<DrJitPeer> peer,
                   std::string variant, std::string what)
      : w_(w),
        r_(std::move(r)),
        peer_(std::move(peer)),
        variant_(std::move(variant)),
        what_(std::move(what)) {
    r_.kind = "peer";
    r_.samples_timed = w.samples.count;
  }

  std::string name() const override { return r_.name; }

  void prepare() override {
    if (const std::string& why = peer_->unavailable(); !why.empty()) {
      skipped_ = why;
      return;
    }
    const DrJitPeer::Run run = peer_->run(variant_, 1, 0, nullptr);
    if (!run.skipped.empty()) {
      skipped_ = "not applicable: " + run.skipped + ", and repeated squaring needs one (see " +
                 "Dr.Jit pow)";
      return;
    }
    r_.build_seconds_cold = run.build_seconds.at(0);
    r_.notes.push_back("bench/peers/drjit_peer.py with " + run.versions + ", LLVM backend, " +
                       std::to_string(run.threads) + " threads (Dr.Jit's default: one per core); " +
                       what_);
    r_.notes.push_back(
        "the light loop unrolled in Python: one fused kernel per scene; JitFlag.FastMath " +
        std::string(run.fast_math ? "on" : "off") + " (Dr.Jit's default)");
    r_.notes.push_back(
        "one Python process per bench round (an untimed evaluation, then one timed), on every "
        "sample; kernel = dr.eval + dr.sync_thread wall time; end-to-end adds numpy to Dr.Jit, "
        "the tracing and Dr.Jit to numpy");
    cold_from_disk_ = run.kernel_cache_disk.at(0);
  }

  void run(bool timed, bool last) override {
    if (!skipped_.empty()) return;
    std::vector<float>& f = w_.outputs.rgb_float;
    const std::size_t n = w_.samples.count;
    if (last) f.resize(std::max(f.size(), 3 * n));
    const DrJitPeer::Run run = peer_->run(variant_, 1, 1, last ? f.data() : nullptr);
    warm_builds_.push_back(run.build_seconds.at(0));
    if (timed) {
      kernel_.push_back(run.kernel_seconds.at(0));
      total_.push_back(run.end_to_end_seconds.at(0));
      trace_.push_back(run.trace_seconds.at(0));
    }
    if (!last) return;
    r_.accuracy = w_.checker.compare(f.data(), 3 * n);
    r_.accuracy_samples = n;
  }

  Result result() const override {
    Result r = r_;
    if (!skipped_.empty()) {
      r.error = "skipped: " + skipped_;
      r.notes.clear();
      return r;
    }
    if (!kernel_.empty()) {
      r.kernel = Summary::of(kernel_);
      r.end_to_end = Summary::of(total_);
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "tracing in Python took %.1f ms (median) per timed evaluation, on top of "
                    "the kernel time",
                    Summary::of(trace_).median * 1e3);
      r.notes.push_back(buf);
    }
    if (!warm_builds_.empty()) r.build_seconds_warm = Summary::of(warm_builds_).median;
    r.notes.push_back(
        std::string("build = an untimed first evaluation (tracing, code generation, LLVM "
                    "compilation or Dr.Jit's kernel cache, one run): cold = the first process, "
                    "in prepare(), ") +
        (cold_from_disk_ ? "which found the kernel in Dr.Jit's disk cache (~/.drjit) from an "
                           "earlier run"
                         : "which compiled it") +
        "; warm = the rounds' processes (median), which load it from that disk cache");
    return r;
  }

 private:
  const Workload& w_;
  Result r_;
  std::shared_ptr<DrJitPeer> peer_;
  std::string variant_, what_;
  std::string skipped_;
  bool cold_from_disk_ = false;
  std::vector<double> kernel_, total_, trace_, warm_builds_;
};

void add_drjit_peers(std::vector<std::unique_ptr<Measurement>>& out, const Workload& w,
                     const std::shared_ptr<HostScene>& host, const PeerOptions& options) {
  auto peer =
      std::make_shared<DrJitPeer>(options.python, *host, planar(w.samples, w.samples.count));
  struct Variant {
    const char* name;
    const char* variant;
    const char* what;
  };
  const Variant variants[] = {
      {"Dr.Jit squaring", "squaring",
       "specular x^n as dr.power(x, int(n)), which Dr.Jit unrolls into squarings and "
       "products while tracing (integer n only); spot cones dr.power with the light's float "
       "exponent"},
      {"Dr.Jit pow", "pow",
       "specular x^n as dr.power(x, n) with n an opaque Float, which dr.power evaluates as "
       "exp2(n log2 x) for any n (x = 0 selected to 0^n); spot cones likewise"},
  };
  for (const Variant& v : variants) {
    Result r;
    r.name = v.name;
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    out.push_back(std::make_unique<DrJitMeasurement>(w, r, peer, v.variant, v.what));
  }
}

}  // namespace

std::vector<std::unique_ptr<Measurement>> make_peer_measurements(Context& context,
                                                                 const Workload& w) {
  return make_peer_measurements(context, w, PeerOptions{});
}

std::vector<std::unique_ptr<Measurement>> make_peer_measurements(Context& context,
                                                                 const Workload& w,
                                                                 const PeerOptions& options) {
  std::vector<std::unique_ptr<Measurement>> out;
  const std::size_t n_sub = w.peer_samples;
  const std::size_t n_full = w.samples.count;
  auto host = std::make_shared<HostScene>(make_host_scene(w.scene));
  {
    Result r;
    r.name = kScalarReferencePeer;
    r.precision = "double";
    r.double_math = true;
    r.bytes_per_sample = bytes_per_sample(Storage::FloatInDoubleOut);
    r.notes.push_back(
        "clshade::shade_reference; the ground truth, so its errors are 0 by construction");
    out.push_back(
        std::make_unique<PeerMeasurement>(w, r, n_sub, true, [&w, n_sub](float*, double* rgb) {
          return wall([&] { shade_reference(w.scene, w.samples.view(0, n_sub), rgb); });
        }));
  }
  {
    Result r;
    r.name = "scalar float (1 thread)";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back("bench/peers/scalar.cpp, -O3 -march=native");
    out.push_back(std::make_unique<PeerMeasurement>(
        w, r, n_sub, false, [&w, host, n_sub](float* rgb, double*) {
          return wall([&] { shade_scalar_float(*host, planar(w.samples, n_sub), rgb); });
        }));
  }
  {
    Result r;
    r.name = "openmp float (" + std::to_string(openmp_threads()) + " threads)";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back(std::string("bench/peers/openmp.cpp, ") + openmp_flags() +
                      "; blocks of 256 samples, lights outer, SIMD over samples, FTZ/DAZ");
    // Fast enough to run on every sample, like clshade's modes.
    out.push_back(std::make_unique<PeerMeasurement>(
        w, r, n_full, false, [&w, host, n_full](float* rgb, double*) {
          return wall([&] { shade_openmp_float(*host, planar(w.samples, n_full), rgb); });
        }));
  }
  {
    Result r;
    r.name = "naive OpenCL kernel";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back(
        "bench/peers/naive.cl: one sample per work-item, float3, normalize, pow; "
        "COPY_HOST_PTR buffers, NULL local size");
    out.push_back(std::make_unique<NaivePeerMeasurement>(context, w, r, n_sub));
  }
  add_halide_peers(out, w, host);
  add_drjit_peers(out, w, host, options);
  return out;
}

}  // namespace clshade::bench
