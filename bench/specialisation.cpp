// clshade-bench --specialisation: the run, its rows' derived figures, targets and header (the
// families in specialisation_families.cpp, the measurements in specialisation_measure.cpp).
#include "specialisation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/clshade.hpp"
#include "cost_model.hpp"
#include "driver_floor.hpp"
#include "machine.hpp"
#include "measure.hpp"
#include "report.hpp"
#include "roofline.hpp"
#include "specialisation_families.hpp"
#include "specialisation_measure.hpp"
#include "temporary_caches.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

// One-line programs the driver floor is the median of: a build takes about 0.15 to 0.3 s.
constexpr int kFloorPrograms = 5;

struct Row {
  Result r;
  std::unique_ptr<FrameRuns> runs;  // null when the row could not be prepared
  std::size_t scene = 0;
};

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

// What the run's steps share.
struct Study {
  const Options& opt;
  Context& context;
  const BenchSamples& samples;
  const std::vector<FamilyScene>& scenes;
  const std::vector<Case>& cases;
  Progress& progress;
  bool failed = false;

  // Records the row's error; a failure that is not a skip is reported and fails the run.
  void fail_row(Result& r, const std::exception& e, bool skipped) {
    r.error = skipped ? std::string("skipped: ") + e.what() : std::string(e.what());
    if (!skipped) {
      failed = true;
      std::cerr << "clshade-bench: " << r.name << ": " << e.what() << "\n";
    }
  }
};

// Every scene's double reference, and a checker against it for the scene's rows.
struct References {
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::vector<double>> values;
  std::vector<std::unique_ptr<AccuracyChecker>> checkers;
  double seconds = 0.0;
};

void compute_references(Study& s, References& refs) {
  const std::size_t n = s.samples.count;
  refs.values.resize(s.scenes.size());
  for (std::size_t i = 0; i < s.scenes.size(); ++i) {
    s.progress.step("double reference: " + s.scenes[i].id);
    refs.values[i].resize(3 * n);
    refs.seconds +=
        compute_reference(s.scenes[i].scene, s.samples, refs.values[i].data(), refs.threads);
    refs.checkers.push_back(
        std::make_unique<AccuracyChecker>(refs.values[i].data(), refs.values[i].size()));
  }
}

// A mode's rows, every case specialised and generic: their builds measured, their frames ready.
void add_mode_rows(Study& s, const Mode& mode, Shader& build_shader, const References& refs,
                   SharedOutputs& outputs, std::vector<Row>& rows) {
  const std::size_t n = s.samples.count;
  const bool dbl = mode.precision == Precision::Reference;
  const Probe probe(s.samples, dbl);
  ShadeOptions base;
  base.precision = mode.precision;
  base.half_storage = mode.half_storage;
  base.specialise = Specialise::Always;
  ShadeOptions generic = base;
  generic.specialise = Specialise::Never;

  // The generic program does not depend on the scene: built once per mode for all families.
  s.progress.step(mode.name + ": generic kernel builds");
  std::optional<BuildTimes> generic_builds;
  std::string generic_error;
  bool generic_skipped = false;
  try {
    generic_builds = measure_builds(build_shader, s.opt.device, s.scenes[0].scene, probe, generic);
  } catch (const DeviceError& e) {
    generic_error = e.what();
    generic_skipped = true;
  } catch (const std::exception& e) {
    generic_error = e.what();
  }

  for (const Case& c : s.cases) {
    const FamilyScene& fs = s.scenes[c.scene];
    s.progress.step(mode.name + " " + c.label + ": specialised kernel builds");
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
      r.name = "clshade " + mode.name + " " + c.label + (specialised ? " specialised" : " generic");
      r.samples_timed = n;
      r.bytes_per_sample = bytes_per_sample(dbl                 ? Storage::FloatInDoubleOut
                                            : mode.half_storage ? Storage::Half
                                                                : Storage::Float);
      const ShadeOptions o = specialised ? base : generic;
      try {
        if (specialised) {
          apply_builds(r, measure_builds(build_shader, s.opt.device, fs.scene, probe, o));
          r.tiering = measure_tiering(s.opt.device, fs.scene, s.samples, probe, o, dbl);
          if (!r.tiering)
            r.notes.push_back(
                "Specialise::WhenReady shades this scene with the generic kernel and builds "
                "nothing (no lights: no light loop to specialise), so it has no tiering figures");
        } else if (generic_builds) {
          apply_builds(r, *generic_builds);
        } else {
          throw std::runtime_error(generic_error);
        }
        row.runs = std::make_unique<FrameRuns>(s.context, fs.scene, s.samples,
                                               *refs.checkers[c.scene], outputs, o, dbl);
      } catch (const DeviceError& e) {
        s.fail_row(r, e, true);
      } catch (const std::exception& e) {
        s.fail_row(r, e, !specialised && generic_skipped);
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

std::vector<Ceiling> prepare_ceilings(Study& s) {
  std::vector<Ceiling> ceilings;
  for (auto& m : make_roofline_measurements(s.context)) {
    s.progress.step(m->name() + ": build");
    Ceiling c;
    try {
      m->prepare();
    } catch (const std::exception& e) {
      c.ok = false;
      c.failed.name = m->name();
      c.failed.kind = "roofline";
      s.fail_row(c.failed, e, false);
    }
    c.m = std::move(m);
    ceilings.push_back(std::move(c));
  }
  return ceilings;
}

// The warm-up rounds, then the timed ones, each over every row and every ceiling.
void run_rounds(Study& s, std::vector<Row>& rows, std::vector<Ceiling>& ceilings) {
  const Options& opt = s.opt;
  const int rounds = opt.warmup + opt.repetitions;
  for (int round = 0; round < rounds; ++round) {
    const bool timed = round >= opt.warmup;
    const std::string what = timed ? ": run " + std::to_string(round - opt.warmup + 1) + "/" +
                                         std::to_string(opt.repetitions)
                                   : ": warm-up";
    for (Row& row : rows) {
      if (!row.runs) continue;
      s.progress.step(row.r.name + what);
      try {
        row.runs->run(timed, round == rounds - 1, row.r);
      } catch (const std::exception& e) {
        row.runs.reset();
        row.r.kernel.reset();
        row.r.end_to_end.reset();
        row.r.accuracy.reset();
        s.fail_row(row.r, e, false);
      }
    }
    for (Ceiling& c : ceilings) {
      if (!c.ok) continue;
      s.progress.step(c.m->name() + what);
      try {
        c.m->run(timed, round == rounds - 1);
      } catch (const std::exception& e) {
        c.ok = false;
        c.failed = c.m->result();
        c.failed.kernel.reset();
        s.fail_row(c.failed, e, false);
      }
    }
  }
}

// The rows' rates, and each specialised row's speed-up and break-even against its generic row.
void derive_figures(std::vector<Row>& rows, const std::vector<FamilyScene>& scenes, std::size_t n,
                    const Roofline& roof, const DriverFloor& floor) {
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
    if (floor.programs > 0)
      s.break_even_frames_floor = saving > 0 ? floor.seconds() / saving : never;
    if (s.tiering && s.tiering->generic_frame_seconds && g->end_to_end &&
        g->end_to_end->median > 0) {
      Result::Tiering& t = *s.tiering;
      const double unloaded = g->end_to_end->median;
      t.median_frame_vs_generic_row = *t.generic_frame_seconds / unloaded;
      t.slowest_frame_vs_generic_row = t.slowest_frame_ratio * *t.generic_frame_seconds / unloaded;
    }
  }
}

Json study_header(const Study& s, const DeviceInfo& dev, const std::string& cmdline,
                  const Shader& build_shader, const TemporaryCaches& caches, const Roofline& roof,
                  const References& refs) {
  const Options& opt = s.opt;
  Json h;
  h["tool"] = "clshade-bench";
  h["mode"] = "specialisation";
  h["device"] = device_json(dev);
  h["driver"] = dev.driver_version;
  h["cpu_model"] = cpu_model();
  h["cpu_threads"] = std::thread::hardware_concurrency();
  h["command_line"] = cmdline;
  h["samples"] = s.samples.count;
  h["repetitions"] = opt.repetitions;
  h["warmup"] = opt.warmup;
  h["modes"] = Json::array();
  for (const Mode& m : opt.modes) h["modes"].push_back(m.name);
  h["families"] = families_json(s.cases, s.scenes, build_shader);
  h["frame"] = "one shade of every sample; frame seconds are the median kernel time";
  h["break_even_formula"] =
      "(build_seconds_cold + first_dispatch_seconds_cold) / (generic - specialised median "
      "kernel seconds); _warm_disk: the same with the disk load; \"never\" when the "
      "specialised kernel is not faster; _tiered: (swap frame - specialised frame + the "
      "generic frames' excess over their median while the build ran) / (that median - "
      "specialised frame); _tiered_vs_idle: the same with the median of the generic frames "
      "shaded after the swap, no build running, in place of that median; _floor: "
      "(driver_floor_build_seconds + driver_floor_first_launch_seconds) / (generic - "
      "specialised median kernel seconds), the break-even that the driver's cost for a "
      "one-line program alone gives";
  h["cache_dir"] = "clshade " + caches.clshade_dir() + ", PoCL " + caches.pocl_dir();
  h["flop_formula"] = flop_formula_text();
  h["byte_formula"] = byte_formula_text();
  h["roofline"] = roofline_json(roof);
  h["reference_seconds"] = refs.seconds;
  h["reference_threads"] = refs.threads;
  return h;
}

}  // namespace

int run_specialisation(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  const double load_start = load_average();
  TemporaryCaches caches;
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  // As an interactive application does at start-up, before the families' builds: the helper's
  // own start-up (the driver's first compile of a process) is then nobody's time to the
  // specialised kernel. The run waits for it, so that it does not share the cores with the
  // first cold build measured.
  std::optional<double> builder_start_seconds;
  if (!opt.cold_builder) {
    const auto t0 = std::chrono::steady_clock::now();
    if (context.start_background_builder(120.0)) builder_start_seconds = seconds_since(t0);
  }
  const std::size_t n = opt.samples;
  const BenchSamples samples = make_bench_samples(n);
  const std::vector<FamilyScene> scenes = family_scenes();
  const std::vector<Case> cases = family_cases();

  const int rounds = opt.warmup + opt.repetitions;
  const std::size_t row_count = 2 * cases.size() * opt.modes.size();
  const std::size_t ceiling_count = dev.has_fp64 ? 3 : 2;
  Progress progress(scenes.size() + opt.modes.size() * (1 + cases.size()) + ceiling_count + 1 +
                        (row_count + ceiling_count) * static_cast<std::size_t>(rounds),
                    true);
  Study study{opt, context, samples, scenes, cases, progress};
  References refs;
  compute_references(study, refs);

  SharedOutputs outputs;
  Shader build_shader(context);
  std::vector<Row> rows;
  for (const Mode& mode : opt.modes) add_mode_rows(study, mode, build_shader, refs, outputs, rows);
  std::vector<Ceiling> ceilings = prepare_ceilings(study);
  run_rounds(study, rows, ceilings);
  // Last, with every build of the run (the helper's included) long finished.
  progress.step("driver floor: one-line programs");
  const DriverFloor floor = measure_driver_floor(context, kFloorPrograms);
  progress.finish();
  std::vector<Result> ceiling_rows;
  for (const Ceiling& c : ceilings) ceiling_rows.push_back(c.ok ? c.m->result() : c.failed);
  const Roofline roof = roofline_from(ceiling_rows);
  derive_figures(rows, scenes, n, roof, floor);
  std::vector<Result> results;
  for (const Row& row : rows) results.push_back(row.r);
  results.insert(results.end(), ceiling_rows.begin(), ceiling_rows.end());

  RunInfo info;
  info.header = study_header(study, dev, cmdline, build_shader, caches, roof, refs);
  info.header["builder_started_ahead"] = builder_start_seconds.has_value();
  info.header["builder_start_seconds"] =
      builder_start_seconds ? Json(*builder_start_seconds) : Json(nullptr);
  info.header["driver_floor_programs"] = floor.programs;
  info.header["driver_floor_build_seconds"] = floor.build_seconds;
  info.header["driver_floor_first_launch_seconds"] = floor.first_launch_seconds;
  info.targets = evaluate_targets(rows, opt.modes);
  emit_run(std::cout, info, results, opt.json, opt.csv, seconds_since(t_start), load_start,
           print_specialisation_table);
  return study.failed ? 1 : 0;
}

}  // namespace clshade::bench
