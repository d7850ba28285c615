#include "specialisation.hpp"

#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/clshade.hpp"
#include "clshade/program_cache.hpp"
#include "cost_model.hpp"
#include "machine.hpp"
#include "measure.hpp"
#include "opencl_util.hpp"
#include "report.hpp"
#include "roofline.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

// The probe that builds and first dispatches shade: one work-group of the widest vector shape,
// so that it meets the same kernel at the same local size as the full frames do.
constexpr std::size_t kProbeSamples = 1024;
// A memory hit costs microseconds: the median of many calls, so one preemption does not count.
constexpr int kMemoryHitCalls = 31;
constexpr int kWarmLoads = 5;

// The machine's real caches stay untouched: clshade's disk cache and PoCL's kernel cache both
// live in a temporary directory for the run. PoCL reads POCL_CACHE_DIR when the platform starts,
// so this must exist before the first Context; clshade reads CLSHADE_CACHE_DIR at each lookup.
class TemporaryCaches {
 public:
  TemporaryCaches() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "clshade-bench-cache-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error("cannot create a temporary cache directory in " +
                               std::filesystem::temp_directory_path().string());
    root_ = pattern;
    clshade_dir_ = root_ + "/clshade";
    pocl_dir_ = root_ + "/pocl";
    std::filesystem::create_directories(clshade_dir_);
    std::filesystem::create_directories(pocl_dir_);
    set("CLSHADE_CACHE_DIR", clshade_dir_);
    set("POCL_CACHE_DIR", pocl_dir_);
  }
  ~TemporaryCaches() {
    for (const auto& [name, value] : saved_) {
      if (value)
        setenv(name.c_str(), value->c_str(), 1);
      else
        unsetenv(name.c_str());
    }
    std::error_code ignored;
    std::filesystem::remove_all(root_, ignored);
  }
  TemporaryCaches(const TemporaryCaches&) = delete;
  TemporaryCaches& operator=(const TemporaryCaches&) = delete;

  const std::string& clshade_dir() const { return clshade_dir_; }
  const std::string& pocl_dir() const { return pocl_dir_; }

 private:
  void set(const std::string& name, const std::string& value) {
    const char* old = std::getenv(name.c_str());
    saved_.emplace_back(name, old ? std::optional<std::string>(old) : std::nullopt);
    setenv(name.c_str(), value.c_str(), 1);
  }
  std::string root_, clshade_dir_, pocl_dir_;
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

struct FamilyScene {
  std::string id;  // the scene's name in rows and tables
  std::string description;
  Scene scene;
  LightMix mix;
  bool specular;
  double shininess;
};

Scene edited(const Scene& base, void (*edit)(SceneDesc&)) {
  SceneDesc d = base.desc();
  edit(d);
  return Scene(std::move(d));
}

// The bench scene's lights and material, changed only where a family needs it: the same
// seeded placements keep the families comparable with the default workload.
std::vector<FamilyScene> family_scenes() {
  std::vector<FamilyScene> s;
  const LightMix directional{0, 0, 1}, points{8, 0, 0}, mixed{4, 4, 1};
  s.push_back({"directional-matte", "1 directional light, matte material (specular 0)",
               edited(make_bench_scene(directional, 32.0f, SpecularModel::Phong),
                      [](SceneDesc& d) {
                        d.materials[0].specular = Vec3{0.0f, 0.0f, 0.0f};
                      }),
               directional, false, 0.0});
  auto quadratic = [](SceneDesc& d) {
    for (Light& l : d.lights) l.attenuation = Vec3{0.0f, 0.0f, 1.0f};
  };
  s.push_back({"point-quadratic", "8 point lights, attenuation (0, 0, 1), Phong, shininess 32",
               edited(make_bench_scene(points, 32.0f, SpecularModel::Phong), quadratic), points,
               true, 32.0});
  s.push_back({"mixed-spots",
               "4 point lights (attenuation (1, 0.1, 0.01)), 4 spots with cones, 1 directional, "
               "Phong, shininess 32",
               make_bench_scene(mixed, 32.0f, SpecularModel::Phong), mixed, true, 32.0});
  s.push_back({"no-lights",
               "the directional-matte scene without its light: the per-sample work alone, "
               "what a frame costs before any light",
               edited(make_bench_scene(directional, 32.0f, SpecularModel::Phong),
                      [](SceneDesc& d) {
                        d.materials[0].specular = Vec3{0.0f, 0.0f, 0.0f};
                        d.lights.clear();
                      }),
               LightMix{0, 0, 0}, false, 0.0});
  s.push_back({"point-quadratic-31.5",
               "the point-quadratic scene with shininess 31.5 (not an integer)",
               edited(make_bench_scene(points, 31.5f, SpecularModel::Phong), quadratic), points,
               true, 31.5});
  return s;
}

// A family's rows: one scene each, except that the shininess family puts the point-quadratic
// scene beside its non-integer twin. Its shininess-32 rows are measured again, as their own
// rows, so that the pair is compared within the same rounds and the repeat shows the noise.
// The no-lights family is the floor under the others: with one light, most of a frame is work
// that does not depend on the lights, which bounds what specialising them can save.
struct Case {
  std::string family;
  std::string label;
  std::size_t scene;
};

std::vector<Case> family_cases() {
  return {{"directional-matte", "directional-matte", 0},
          {"point-quadratic", "point-quadratic", 1},
          {"mixed-spots", "mixed-spots", 2},
          {"integer-shininess", "shininess-32", 1},
          {"integer-shininess", "shininess-31.5", 4},
          {"no-lights", "no-lights", 3}};
}

struct BuildTimes {
  double cold = 0.0, cold_first_dispatch = 0.0;
  double warm_disk = 0.0, warm_disk_max = 0.0, warm_disk_first_dispatch = 0.0;
  double memory = 0.0;
  std::vector<std::string> notes;
};

class Probe {
 public:
  Probe(const BenchSamples& samples, bool dbl)
      : n_(std::min(samples.count, kProbeSamples)),
        samples_(samples.view(0, n_)),
        f_(dbl ? 0 : 3 * n_),
        d_(dbl ? 3 * n_ : 0) {
    if (dbl)
      out_.rgb_double = d_;
    else
      out_.rgb = f_;
  }
  // The wall time of one shade of the probe.
  double shade(Shader& shader, const Scene& scene, const ShadeOptions& o) const {
    return shader.shade(scene, samples_, out_, o).total_seconds;
  }
  // What the first dispatch costs beyond the next one: the driver's compile of the kernels for
  // their local size, on PoCL.
  double first_dispatch_extra(Shader& shader, const Scene& scene, const ShadeOptions& o) const {
    const double first = shade(shader, scene, o);
    const double second = shade(shader, scene, o);
    return std::max(0.0, first - second);
  }

 private:
  std::size_t n_;
  Samples samples_;
  std::vector<float> f_;
  std::vector<double> d_;
  Outputs out_;
};

// The three ways a program is obtained, in the order a user meets them.
BuildTimes measure_builds(Shader& shader, const std::string& device, const Scene& scene,
                          const Probe& probe, const ShadeOptions& o) {
  BuildTimes t;
  ShadeOptions cold = o;
  cold.build_nonce = random_nonce();
  const ProgramCacheCounters c0 = program_cache_counters();
  t.cold = shader.prepare(scene, cold).seconds;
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

// The background builder the library uses now (host/lib/background.hpp).
std::string builder_name() {
  const char* v = std::getenv("CLSHADE_BUILDER");
  const std::string s = v ? v : "";
  return s == "wait" || s == "thread" ? s : "process";
}

// Specialise::WhenReady as a new process meets a new feature set: a fresh Context, the generic
// programs in the disk cache (measure_builds stored them), the scene's specialised program new
// to every cache (a build nonce). A small call first, then frames of every sample back to back
// until the specialised kernel shades one, then a few more.
constexpr double kTieringPatienceSeconds = 120.0;
constexpr int kSpecialisedFrames = 5;

Result::Tiering measure_tiering(const std::string& device, const Scene& scene,
                                const BenchSamples& samples, const Probe& probe, ShadeOptions o,
                                bool dbl) {
  o.specialise = Specialise::WhenReady;
  o.build_nonce = random_nonce();
  Context fresh(device);
  Shader shader(fresh);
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
  t.generic_frames = generic.size();
  // The swap frame is not a specialised frame of the steady state.
  t.specialised_frame_seconds =
      Summary::of(std::vector<double>(specialised.begin() + 1, specialised.end())).median;
  double slowdown = 0;
  if (generic.size() > 1) {
    const std::vector<double> steady(generic.begin() + 1, generic.end());
    const double median = Summary::of(steady).median;
    t.generic_frame_seconds = median;
    t.slowest_frame_ratio = Summary::of(steady).max / median;
    for (double g : steady) slowdown += std::max(0.0, g - median);
  }
  const double generic_frame = t.generic_frame_seconds.value_or(t.first_result_seconds);
  const double saving = generic_frame - t.specialised_frame_seconds;
  const double cost = std::max(0.0, t.swap_frame_seconds - t.specialised_frame_seconds) + slowdown;
  t.break_even_frames = saving > 0 ? cost / saving : std::numeric_limits<double>::infinity();
  return t;
}

// One row's timed frames: the whole sample set through Shader::shade on the run's Context.
class FrameRuns {
 public:
  FrameRuns(Context& context, const Scene& scene, const BenchSamples& samples,
            const AccuracyChecker& checker, SharedOutputs& outputs, const ShadeOptions& o, bool dbl)
      : shader_(context),
        scene_(scene),
        samples_(samples),
        checker_(checker),
        outputs_(outputs),
        options_(o),
        dbl_(dbl) {}

  void run(bool timed, bool last, Result& r) {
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

  // One per timed round, in round order.
  const std::vector<double>& kernel_times() const { return kernel_; }

  void summarise(Result& r) const {
    if (kernel_.empty()) return;
    r.kernel = Summary::of(kernel_);
    r.end_to_end = Summary::of(total_);
  }

 private:
  Shader shader_;
  const Scene& scene_;
  const BenchSamples& samples_;
  const AccuracyChecker& checker_;
  SharedOutputs& outputs_;
  ShadeOptions options_;
  bool dbl_;
  std::vector<double> kernel_, total_;
};

struct Row {
  Result r;
  std::unique_ptr<FrameRuns> runs;  // null when the row could not be prepared
  std::size_t scene = 0;
};

void apply_builds(Result& r, const BuildTimes& b) {
  r.build_seconds_cold = b.cold;
  r.first_dispatch_seconds_cold = b.cold_first_dispatch;
  r.build_seconds_warm_disk = b.warm_disk;
  r.build_seconds_warm_disk_max = b.warm_disk_max;
  r.first_dispatch_seconds_warm_disk = b.warm_disk_first_dispatch;
  r.build_seconds_warm_memory = b.memory;
  // The existing key keeps its meaning: what a second process pays.
  r.build_seconds_warm = b.warm_disk;
  r.notes.insert(r.notes.end(), b.notes.begin(), b.notes.end());
}

const Row* find_row(const std::vector<Row>& rows, const std::string& precision,
                    const std::string& label, bool specialised) {
  for (const Row& row : rows) {
    const Result& r = row.r;
    if (r.precision == precision && r.scene == label && r.specialised == specialised &&
        r.error.empty() && r.kernel && row.runs)
      return &row;
  }
  return nullptr;
}

const Result* find(const std::vector<Row>& rows, const std::string& precision,
                   const std::string& label, bool specialised) {
  const Row* row = find_row(rows, precision, label, specialised);
  return row ? &row->r : nullptr;
}

std::vector<Target> evaluate_targets(const std::vector<Row>& rows, const std::vector<Mode>& modes) {
  std::vector<Target> targets;
  for (const Mode& mode : modes) {
    const std::string m = " (" + mode.name + ")";
    Target speed{"directional_matte_speedup_" + mode.name,
                 "directional-only matte: specialised >= 1.5x generic" + m,
                 {},
                 1.5,
                 "x",
                 {}};
    if (const Result* s = find(rows, mode.name, "directional-matte", true);
        s && s->speedup_vs_generic) {
      speed.value = *s->speedup_vs_generic;
      speed.met = *speed.value >= speed.threshold;
    }
    targets.push_back(speed);

    // The slowest load of the mode's specialised programs, as a process would see it: the
    // load itself and whatever its first dispatch still compiles.
    Target load{"warm_disk_load_" + mode.name,
                "warm disk-cache load (+ first dispatch), slowest family, < 20 ms" + m,
                {},
                20.0,
                "ms",
                {},
                "<"};
    for (const Row& row : rows) {
      const Result& r = row.r;
      if (r.precision != mode.name || r.specialised != true || !r.build_seconds_warm_disk) continue;
      const double ms =
          1e3 * (*r.build_seconds_warm_disk + r.first_dispatch_seconds_warm_disk.value_or(0.0));
      load.value = std::max(load.value.value_or(0.0), ms);
    }
    if (load.value) load.met = *load.value < load.threshold;
    targets.push_back(load);

    // "Measurably", on a machine whose load halves a kernel's speed now and then: the medians
    // 5% apart, and the integer scene faster in at least 3 of every 4 rounds. In each round
    // the two rows run milliseconds apart, so a round compares them under the same load; by chance
    // alone (a sign test) 16 or more of 21 rounds happen about once in 75 runs.
    Target shin{"integer_shininess_speedup_" + mode.name,
                "specialised shininess 32 vs 31.5: >= 1.05x, faster in >= 3/4 of rounds",
                {},
                1.05,
                "x",
                {}};
    const Row* a = find_row(rows, mode.name, "shininess-32", true);
    const Row* b = find_row(rows, mode.name, "shininess-31.5", true);
    if (a && b && a->r.kernel->median > 0) {
      const std::vector<double>& ta = a->runs->kernel_times();
      const std::vector<double>& tb = b->runs->kernel_times();
      const std::size_t rounds = std::min(ta.size(), tb.size());
      std::size_t wins = 0;
      for (std::size_t i = 0; i < rounds; ++i) wins += ta[i] < tb[i] ? 1 : 0;
      shin.value = b->r.kernel->median / a->r.kernel->median;
      shin.met = *shin.value >= shin.threshold && 4 * wins >= 3 * rounds;
      shin.description += " (" + std::to_string(wins) + "/" + std::to_string(rounds) + ")";
    }
    shin.description += m;
    targets.push_back(shin);
  }
  return targets;
}

}  // namespace

int run_specialisation(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  const double load_start = load_average();
  TemporaryCaches caches;
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  const std::size_t n = opt.samples;
  const BenchSamples samples = make_bench_samples(n);
  const std::vector<FamilyScene> scenes = family_scenes();
  const std::vector<Case> cases = family_cases();

  const int rounds = opt.warmup + opt.repetitions;
  const std::size_t row_count = 2 * cases.size() * opt.modes.size();
  const std::size_t ceiling_count = dev.has_fp64 ? 3 : 2;
  Progress progress(scenes.size() + opt.modes.size() * (1 + cases.size()) + ceiling_count +
                        (row_count + ceiling_count) * static_cast<std::size_t>(rounds),
                    true);

  const unsigned ref_threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::vector<double>> references(scenes.size());
  std::vector<std::unique_ptr<AccuracyChecker>> checkers;
  double reference_seconds = 0.0;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    progress.step("double reference: " + scenes[i].id);
    references[i].resize(3 * n);
    reference_seconds +=
        compute_reference(scenes[i].scene, samples, references[i].data(), ref_threads);
    checkers.push_back(
        std::make_unique<AccuracyChecker>(references[i].data(), references[i].size()));
  }

  SharedOutputs outputs;
  Shader build_shader(context);
  std::vector<Row> rows;
  bool failed = false;
  auto fail_row = [&](Result& r, const std::exception& e, bool skipped) {
    r.error = skipped ? std::string("skipped: ") + e.what() : std::string(e.what());
    if (!skipped) {
      failed = true;
      std::cerr << "clshade-bench: " << r.name << ": " << e.what() << "\n";
    }
  };
  for (const Mode& mode : opt.modes) {
    const bool dbl = mode.precision == Precision::Reference;
    const Probe probe(samples, dbl);
    ShadeOptions base;
    base.precision = mode.precision;
    base.half_storage = mode.half_storage;
    base.specialise = Specialise::Always;
    ShadeOptions generic = base;
    generic.specialise = Specialise::Never;

    // The generic program does not depend on the scene: built once per mode for all families.
    progress.step(mode.name + ": generic kernel builds");
    std::optional<BuildTimes> generic_builds;
    std::string generic_error;
    bool generic_skipped = false;
    try {
      generic_builds = measure_builds(build_shader, opt.device, scenes[0].scene, probe, generic);
    } catch (const DeviceError& e) {
      generic_error = e.what();
      generic_skipped = true;
    } catch (const std::exception& e) {
      generic_error = e.what();
    }

    for (const Case& c : cases) {
      const FamilyScene& fs = scenes[c.scene];
      progress.step(mode.name + " " + c.label + ": specialised kernel builds");
      for (const bool specialised : {true, false}) {
        Row row;
        row.scene = c.scene;
        Result& r = row.r;
        r.kind = "clshade";
        r.precision = mode.name;
        r.double_math = dbl;
        r.family = c.family;
        r.scene = c.label;
        r.shininess = fs.specular ? std::optional<double>(fs.shininess) : std::nullopt;
        r.specialised = specialised;
        r.name =
            "clshade " + mode.name + " " + c.label + (specialised ? " specialised" : " generic");
        r.samples_timed = n;
        r.bytes_per_sample = bytes_per_sample(dbl                 ? Storage::FloatInDoubleOut
                                              : mode.half_storage ? Storage::Half
                                                                  : Storage::Float);
        const ShadeOptions o = specialised ? base : generic;
        try {
          if (specialised) {
            apply_builds(r, measure_builds(build_shader, opt.device, fs.scene, probe, o));
            r.tiering = measure_tiering(opt.device, fs.scene, samples, probe, o, dbl);
          } else if (generic_builds) {
            apply_builds(r, *generic_builds);
          } else {
            throw std::runtime_error(generic_error);
          }
          row.runs = std::make_unique<FrameRuns>(context, fs.scene, samples, *checkers[c.scene],
                                                 outputs, o, dbl);
        } catch (const DeviceError& e) {
          fail_row(r, e, true);
        } catch (const std::exception& e) {
          fail_row(r, e, !specialised && generic_skipped);
        }
        rows.push_back(std::move(row));
      }
    }
  }

  // The ceilings tell a bandwidth-bound family from a compute-bound one: measured in the same
  // rounds, under the same load.
  struct Ceiling {
    std::unique_ptr<Measurement> m;
    Result failed;
    bool ok = true;
  };
  std::vector<Ceiling> ceilings;
  for (auto& m : make_roofline_measurements(context)) {
    progress.step(m->name() + ": build");
    Ceiling c;
    try {
      m->prepare();
    } catch (const std::exception& e) {
      c.ok = false;
      c.failed.name = m->name();
      c.failed.kind = "roofline";
      fail_row(c.failed, e, false);
    }
    c.m = std::move(m);
    ceilings.push_back(std::move(c));
  }

  for (int round = 0; round < rounds; ++round) {
    const bool timed = round >= opt.warmup;
    const std::string what = timed ? ": run " + std::to_string(round - opt.warmup + 1) + "/" +
                                         std::to_string(opt.repetitions)
                                   : ": warm-up";
    for (Row& row : rows) {
      if (!row.runs) continue;
      progress.step(row.r.name + what);
      try {
        row.runs->run(timed, round == rounds - 1, row.r);
      } catch (const std::exception& e) {
        row.runs.reset();
        row.r.kernel.reset();
        row.r.end_to_end.reset();
        row.r.accuracy.reset();
        fail_row(row.r, e, false);
      }
    }
    for (Ceiling& c : ceilings) {
      if (!c.ok) continue;
      progress.step(c.m->name() + what);
      try {
        c.m->run(timed, round == rounds - 1);
      } catch (const std::exception& e) {
        c.ok = false;
        c.failed = c.m->result();
        c.failed.kernel.reset();
        fail_row(c.failed, e, false);
      }
    }
  }
  progress.finish();
  std::vector<Result> ceiling_rows;
  for (const Ceiling& c : ceilings) ceiling_rows.push_back(c.ok ? c.m->result() : c.failed);
  const Roofline roof = roofline_from(ceiling_rows);

  for (Row& row : rows) {
    if (row.runs) row.runs->summarise(row.r);
    const FamilyScene& fs = scenes[row.scene];
    const SpecularModel model = SpecularModel::Phong;
    derive_rates(row.r, n, fs.mix.total(), flops_per_sample(model),
                 flops_per_sample_light(fs.mix, model), roof);
    // No sample-lights without lights; the bytes are still moved.
    if (fs.mix.total() == 0 && row.r.kernel && row.r.kernel->median > 0)
      row.r.gbytes_per_s = n * row.r.bytes_per_sample / row.r.kernel->median * 1e-9;
  }
  for (Row& row : rows) {
    Result& s = row.r;
    if (s.specialised != true || !s.kernel) continue;
    const Result* g = find(rows, s.precision, s.scene, false);
    if (!g) continue;
    s.speedup_vs_generic = g->kernel->median / s.kernel->median;
    const double saving = g->kernel->median - s.kernel->median;
    const double never = std::numeric_limits<double>::infinity();
    const double cold = *s.build_seconds_cold + s.first_dispatch_seconds_cold.value_or(0.0);
    const double disk =
        *s.build_seconds_warm_disk + s.first_dispatch_seconds_warm_disk.value_or(0.0);
    s.break_even_frames = saving > 0 ? cold / saving : never;
    s.break_even_frames_warm_disk = saving > 0 ? disk / saving : never;
  }
  std::vector<Result> results;
  for (const Row& row : rows) results.push_back(row.r);
  results.insert(results.end(), ceiling_rows.begin(), ceiling_rows.end());

  RunInfo info;
  Json& h = info.header;
  h["tool"] = "clshade-bench";
  h["mode"] = "specialisation";
  h["device"] = device_json(dev);
  h["driver"] = dev.driver_version;
  h["cpu_model"] = cpu_model();
  h["cpu_threads"] = std::thread::hardware_concurrency();
  h["command_line"] = cmdline;
  h["samples"] = n;
  h["repetitions"] = opt.repetitions;
  h["warmup"] = opt.warmup;
  h["modes"] = Json::array();
  for (const Mode& m : opt.modes) h["modes"].push_back(m.name);
  Json families = Json::array();
  for (const Case& c : cases) {
    const FamilyScene& fs = scenes[c.scene];
    Json f;
    f["family"] = c.family;
    f["name"] = c.label;
    f["description"] = fs.description;
    f["lights"] = {
        {"point", fs.mix.point}, {"spot", fs.mix.spot}, {"directional", fs.mix.directional}};
    f["light_count"] = fs.mix.total();
    f["specular"] = fs.specular;
    f["shininess"] = fs.specular ? Json(fs.shininess) : Json(nullptr);
    {
      const std::string options = build_shader.kernel_options(fs.scene);
      const std::size_t at = options.find(" -DCLSHADE_SPECIALISED");
      f["specialised_defines"] = at == std::string::npos ? "" : options.substr(at);
    }
    families.push_back(f);
  }
  h["families"] = families;
  h["frame"] = "one shade of every sample; frame seconds are the median kernel time";
  h["break_even_formula"] =
      "(build_seconds_cold + first_dispatch_seconds_cold) / (generic - specialised median "
      "kernel seconds); _warm_disk: the same with the disk load; \"never\" when the "
      "specialised kernel is not faster";
  h["cache_dir"] = "clshade " + caches.clshade_dir() + ", PoCL " + caches.pocl_dir();
  h["flop_formula"] = flop_formula_text();
  h["byte_formula"] = byte_formula_text();
  h["roofline"] = roofline_json(roof);
  h["reference_seconds"] = reference_seconds;
  h["reference_threads"] = ref_threads;
  info.targets = evaluate_targets(rows, opt.modes);
  emit_run(std::cout, info, results, opt.json, opt.csv, seconds_since(t_start), load_start,
           print_specialisation_table);
  return failed ? 1 : 0;
}

}  // namespace clshade::bench
