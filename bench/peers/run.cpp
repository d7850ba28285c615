// Times every peer on the bench's samples, the same way for all of them: warm-up runs, then
// timed runs, outputs checked against the double reference.
#include <chrono>
#include <functional>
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

// Runs `run` warm-up + repetitions times on `n` samples; times are scaled to the full count.
Result time_peer(const Workload& w, Result r, std::size_t n, const std::function<RunTimes()>& run) {
  r.kind = "peer";
  r.samples_timed = n;
  r.time_scale = static_cast<double>(w.samples.count) / static_cast<double>(n);
  if (n < w.samples.count) {
    r.notes.push_back("timed on the first " + std::to_string(n) + " of " +
                      std::to_string(w.samples.count) +
                      " samples (i.i.d., so representative); times scaled to the full count, "
                      "errors over the subset");
  }
  std::vector<double> kernel, total;
  try {
    for (int i = 0; i < w.warmup + w.repetitions; ++i) {
      w.progress.step(r.name + (i < w.warmup ? ": warm-up" : ": run"));
      const RunTimes t = run();
      if (i < w.warmup) continue;
      kernel.push_back(t.kernel);
      total.push_back(t.end_to_end);
    }
  } catch (const std::exception& e) {
    r.error = e.what();
    return r;
  }
  r.kernel = Summary::of(kernel).scaled(r.time_scale);
  r.end_to_end = Summary::of(total).scaled(r.time_scale);
  return r;
}

template <typename F>
RunTimes wall(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = seconds_since(t0);
  return {s, s};
}

}  // namespace

std::size_t peer_steps(int repetitions, int warmup) {
  return 4 * static_cast<std::size_t>(repetitions + warmup + 1) + 1;
}

std::vector<Result> run_peers(Context& context, const Workload& w) {
  std::vector<Result> rows;
  const std::size_t n_sub = w.peer_samples;
  const std::size_t n_full = w.samples.count;
  const HostScene host = make_host_scene(w.scene);
  std::vector<float> out_f(3 * n_full);
  std::vector<double> out_d(3 * n_sub);

  {
    Result r;
    r.name = kScalarReferencePeer;
    r.precision = "double";
    r.double_math = true;
    r.bytes_per_sample = bytes_per_sample(Storage::FloatInDoubleOut);
    r.notes.push_back(
        "clshade::shade_reference; the ground truth, so its errors are 0 by "
        "construction");
    const Samples view = w.samples.view(0, n_sub);
    r = time_peer(w, r, n_sub,
                  [&] { return wall([&] { shade_reference(w.scene, view, out_d.data()); }); });
    w.progress.step(r.name + ": accuracy");
    if (r.error.empty()) {
      r.accuracy = w.checker.compare(out_d.data(), 3 * n_sub);
      r.accuracy_samples = n_sub;
    }
    rows.push_back(r);
  }
  {
    Result r;
    r.name = "scalar float (1 thread)";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back("bench/peers/scalar.cpp, -O3 -march=native");
    const PlanarSamples in = planar(w.samples, n_sub);
    r = time_peer(w, r, n_sub,
                  [&] { return wall([&] { shade_scalar_float(host, in, out_f.data()); }); });
    w.progress.step(r.name + ": accuracy");
    if (r.error.empty()) {
      r.accuracy = w.checker.compare(out_f.data(), 3 * n_sub);
      r.accuracy_samples = n_sub;
    }
    rows.push_back(r);
  }
  {
    Result r;
    r.name = "openmp float (" + std::to_string(openmp_threads()) + " threads)";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back(std::string("bench/peers/openmp.cpp, ") + openmp_flags() +
                      "; blocks of 256 samples, lights outer, SIMD over samples");
    // Fast enough to run on every sample, like clshade's modes.
    const PlanarSamples in = planar(w.samples, n_full);
    r = time_peer(w, r, n_full,
                  [&] { return wall([&] { shade_openmp_float(host, in, out_f.data()); }); });
    w.progress.step(r.name + ": accuracy");
    if (r.error.empty()) {
      r.accuracy = w.checker.compare(out_f.data(), 3 * n_full);
      r.accuracy_samples = n_full;
    }
    rows.push_back(r);
  }
  {
    Result r;
    r.name = "naive OpenCL kernel";
    r.precision = "float";
    r.bytes_per_sample = bytes_per_sample(Storage::Float);
    r.notes.push_back(
        "bench/peers/naive.cl: one sample per work-item, float3, normalize, pow; "
        "COPY_HOST_PTR buffers, NULL local size");
    w.progress.step(r.name + ": build");
    try {
      NaiveKernel naive(context);
      r.build_seconds_cold = naive.build_seconds_cold();
      r.build_seconds_warm = naive.build_seconds_warm();
      const PlanarSamples in = planar(w.samples, n_sub);
      r = time_peer(w, r, n_sub, [&] {
        const NaiveKernel::Timing t = naive.run(w.scene, in, out_f.data());
        return RunTimes{t.kernel_seconds, t.end_to_end_seconds};
      });
    } catch (const std::exception& e) {
      r.kind = "peer";
      r.error = e.what();
    }
    w.progress.step(r.name + ": accuracy");
    if (r.error.empty()) {
      r.accuracy = w.checker.compare(out_f.data(), 3 * n_sub);
      r.accuracy_samples = n_sub;
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace clshade::bench
