// The peers as measurements: every one runs on the bench's samples and is timed and checked
// the same way as clshade's modes.
#include <chrono>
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

}  // namespace

std::vector<std::unique_ptr<Measurement>> make_peer_measurements(Context& context,
                                                                 const Workload& w) {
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
  return out;
}

}  // namespace clshade::bench
