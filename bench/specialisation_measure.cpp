// clshade-bench --specialisation's measurements: a row's frames, the cold build, disk load and
// memory hit of a scene's programs, and Specialise::WhenReady's switch to them.
#include "specialisation_measure.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "clshade/program_cache.hpp"
#include "opencl_util.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

// The probe that builds and first dispatches shade: one work-group of the widest vector shape,
// so that it meets the same kernel at the same local size as the full frames do.
constexpr std::size_t kProbeSamples = 1024;
// A memory hit costs microseconds: the median of many calls, so one preemption does not count.
constexpr int kMemoryHitCalls = 31;
constexpr int kWarmLoads = 5;

// The background builder the library uses now (host/lib/background.hpp).
std::string builder_name() {
  const char* v = std::getenv("CLSHADE_BUILDER");
  const std::string s = v ? v : "";
  return s == "wait" || s == "thread" ? s : "process";
}

constexpr double kTieringPatienceSeconds = 120.0;
constexpr int kSpecialisedFrames = 5;
// Generic frames after the specialised ones, with no build running: the yardstick for the
// frames shaded during the build.
constexpr int kIdleFrames = 30;

}  // namespace

FrameRuns::FrameRuns(Context& context, const Scene& scene, const BenchSamples& samples,
                     const AccuracyChecker& checker, SharedOutputs& outputs, const ShadeOptions& o,
                     bool dbl)
    : shader_(context),
      scene_(scene),
      samples_(samples),
      checker_(checker),
      outputs_(outputs),
      options_(o),
      dbl_(dbl) {}

void FrameRuns::run(bool timed, bool last, Result& r) {
  const std::size_t n = samples_.count;
  Outputs out;
  std::vector<float>& f = outputs_.rgb_float;
  std::vector<double>& d = outputs_.rgb_double;
  if (dbl_) {
    d.resize(std::max(d.size(), 3 * n));
    out.rgb_double = d;
  } else {
    f.resize(std::max(f.size(), 3 * n));
    out.rgb = f;
  }
  const ShadeStats s = shader_.shade(scene_, samples_.view(), out, options_);
  if (timed) {
    kernel_.push_back(kernel_seconds(s));
    total_.push_back(s.total_seconds);
  }
  if (!last) return;
  r.accuracy = dbl_ ? checker_.compare(d.data(), 3 * n) : checker_.compare(f.data(), 3 * n);
  r.accuracy_samples = n;
  r.vector_width = s.vector_width;
  r.shape = s.vector_width > 1 ? "vector" : "scalar";
}

void FrameRuns::summarise(Result& r) const {
  if (kernel_.empty()) return;
  r.kernel = Summary::of(kernel_);
  r.end_to_end = Summary::of(total_);
}

Probe::Probe(const BenchSamples& samples, bool dbl)
    : n_(std::min(samples.count, kProbeSamples)),
      samples_(samples.view(0, n_)),
      f_(dbl ? 0 : 3 * n_),
      d_(dbl ? 3 * n_ : 0) {
  if (dbl)
    out_.rgb_double = d_;
  else
    out_.rgb = f_;
}

double Probe::shade(Shader& shader, const Scene& scene, const ShadeOptions& o) const {
  return shader.shade(scene, samples_, out_, o).total_seconds;
}

double Probe::first_dispatch_extra(Shader& shader, const Scene& scene,
                                   const ShadeOptions& o) const {
  const double first = shade(shader, scene, o);
  const double second = shade(shader, scene, o);
  return std::max(0.0, first - second);
}

BuildTimes measure_builds(Shader& shader, const std::string& device, const Scene& scene,
                          const Probe& probe, const ShadeOptions& o) {
  BuildTimes t;
  ShadeOptions cold = o;
  cold.build_nonce = random_nonce();
  const ProgramCacheCounters c0 = program_cache_counters();
  const PrepareStats built = shader.prepare(scene, cold);
  t.cold = built.seconds;
  t.cold_compile = built.build_seconds;
  t.cold_first_launch = built.first_launch_seconds;
  if (program_cache_counters().builds == c0.builds)
    t.notes.push_back("the build_nonce build was not a build: build_seconds_cold is a cache hit");
  t.cold_first_dispatch = probe.first_dispatch_extra(shader, scene, cold);

  // Populated the way `clshade warm` does it: prepare launches the kernels before it stores
  // the program, so the entry holds what the driver compiled there too.
  shader.prepare(scene, o);

  // A load takes milliseconds, so one preemption on a shared machine would decide it: the
  // median over several fresh Contexts, with the slowest kept too.
  std::vector<double> loads, first_dispatches;
  for (int i = 0; i < kWarmLoads; ++i) {
    Context fresh(device);
    Shader fresh_shader(fresh);
    const ProgramCacheCounters c1 = program_cache_counters();
    loads.push_back(fresh_shader.prepare(scene, o).seconds);
    const ProgramCacheCounters c2 = program_cache_counters();
    if (c2.disk_loads == c1.disk_loads && i == 0)
      t.notes.push_back(c2.builds > c1.builds
                            ? "the fresh Context built the program instead of loading it from "
                              "the disk cache: build_seconds_warm_disk is a build"
                            : "the fresh Context did not load the program from the disk cache");
    first_dispatches.push_back(probe.first_dispatch_extra(fresh_shader, scene, o));
  }
  t.warm_disk = Summary::of(loads).median;
  t.warm_disk_max = Summary::of(loads).max;
  t.warm_disk_first_dispatch = Summary::of(first_dispatches).median;

  std::vector<double> hits;
  for (int i = 0; i < kMemoryHitCalls; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const PrepareStats reported = shader.prepare(scene, o);
    hits.push_back(seconds_since(t0));
    if (reported.source != PrepareStats::Source::Memory && i == 0)
      t.notes.push_back("Shader::prepare on a program already in the Context reported a build");
  }
  t.memory = Summary::of(hits).median;
  return t;
}

void apply_builds(Result& r, const BuildTimes& b) {
  r.build_seconds_cold = b.cold;
  r.first_dispatch_seconds_cold = b.cold_first_dispatch;
  r.build_seconds_cold_compile = b.cold_compile;
  r.build_seconds_cold_first_launch = b.cold_first_launch;
  r.build_seconds_warm_disk = b.warm_disk;
  r.build_seconds_warm_disk_max = b.warm_disk_max;
  r.first_dispatch_seconds_warm_disk = b.warm_disk_first_dispatch;
  r.build_seconds_warm_memory = b.memory;
  // The existing key keeps its meaning: what a second process pays.
  r.build_seconds_warm = b.warm_disk;
  r.notes.insert(r.notes.end(), b.notes.begin(), b.notes.end());
}

std::optional<Result::Tiering> measure_tiering(const std::string& device, const Scene& scene,
                                               const BenchSamples& samples, const Probe& probe,
                                               ShadeOptions o, bool dbl) {
  o.specialise = Specialise::WhenReady;
  o.build_nonce = random_nonce();
  Context fresh(device);
  Shader shader(fresh);
  if (shader.kernel_options(scene, o).find("-DCLSHADE_SPECIALISED") == std::string::npos)
    return std::nullopt;
  Result::Tiering t;
  t.builder = builder_name();
  const auto t0 = std::chrono::steady_clock::now();
  t.first_result_seconds = probe.shade(shader, scene, o);
  const std::size_t n = samples.count;
  std::vector<float> f(dbl ? 0 : 3 * n);
  std::vector<double> d(dbl ? 3 * n : 0);
  Outputs out;
  if (dbl)
    out.rgb_double = d;
  else
    out.rgb = f;
  std::vector<double> generic, specialised;
  for (;;) {
    const ShadeStats s = shader.shade(scene, samples.view(), out, o);
    if (s.specialised) {
      if (specialised.empty()) {
        t.seconds_to_specialised = seconds_since(t0);
        t.swap_frame_seconds = s.total_seconds;
      }
      specialised.push_back(s.total_seconds);
      if (specialised.size() > kSpecialisedFrames) break;
    } else {
      generic.push_back(s.total_seconds);
      if (seconds_since(t0) > kTieringPatienceSeconds)
        throw std::runtime_error("the specialised kernel was not in use after " +
                                 std::to_string(kTieringPatienceSeconds) + " s");
    }
  }
  ShadeOptions idle_options = o;
  idle_options.specialise = Specialise::Never;
  idle_options.build_nonce = {};  // the generic program the frames above used, not a new build
  std::vector<double> idle;
  for (int i = 0; i < kIdleFrames; ++i)
    idle.push_back(shader.shade(scene, samples.view(), out, idle_options).total_seconds);
  const Summary quiet = Summary::of(idle);
  t.idle_frames = idle.size();
  t.idle_frame_seconds = quiet.median;
  t.idle_slowest_ratio = quiet.max / quiet.median;
  t.generic_frames = generic.size();
  // The swap frame is not a specialised frame of the steady state.
  t.specialised_frame_seconds =
      Summary::of(std::vector<double>(specialised.begin() + 1, specialised.end())).median;
  double slowdown = 0;
  if (generic.size() > 1) {
    const std::vector<double> steady(generic.begin() + 1, generic.end());
    const Summary during = Summary::of(steady);
    const double median = during.median;
    t.generic_frame_seconds = median;
    t.slowest_frame_ratio = during.max / median;
    for (double g : steady) slowdown += std::max(0.0, g - median);
    t.median_frame_vs_idle = median / quiet.median;
    t.slowest_frame_vs_idle = during.max / quiet.median;
  }
  const double generic_frame = t.generic_frame_seconds.value_or(t.first_result_seconds);
  const double saving = generic_frame - t.specialised_frame_seconds;
  const double swap_extra = std::max(0.0, t.swap_frame_seconds - t.specialised_frame_seconds);
  const double cost = swap_extra + slowdown;
  t.break_even_frames = saving > 0 ? cost / saving : std::numeric_limits<double>::infinity();
  double taken = swap_extra;
  for (std::size_t i = 1; i < generic.size(); ++i)
    taken += std::max(0.0, generic[i] - quiet.median);
  const double saving_vs_idle = quiet.median - t.specialised_frame_seconds;
  t.break_even_frames_vs_idle =
      saving_vs_idle > 0 ? taken / saving_vs_idle : std::numeric_limits<double>::infinity();
  return t;
}

}  // namespace clshade::bench
