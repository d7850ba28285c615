// clshade-bench: clshade's shading kernels in every precision mode, measured against peers and
// against the device's own roofline on one seeded workload. See docs/PERFORMANCE.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/clshade.hpp"
#include "cost_model.hpp"
#include "culling.hpp"
#include "machine.hpp"
#include "measure.hpp"
#include "options.hpp"
#include "peers/peers.hpp"
#include "python_api.hpp"
#include "report.hpp"
#include "roofline.hpp"
#include "specialisation.hpp"
#include "targets.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

// The workload's sizes and the flop counts its rates are derived with.
struct RunShape {
  std::size_t n = 0;       // samples
  std::size_t peer_n = 0;  // samples the slower peers shade
  unsigned lights = 0;
  double fps = 0.0, fpsl = 0.0;  // flops per sample, per sample-light
};

RunShape run_shape(const Options& opt) {
  RunShape s;
  s.n = opt.samples;
  s.lights = opt.lights.total();
  s.peer_n = std::min(s.n, std::max<std::size_t>(s.n / 16, 65536));
  s.fps = flops_per_sample(opt.specular_model);
  s.fpsl = flops_per_sample_light(opt.lights, opt.specular_model);
  return s;
}

// Every measurement of the run, prepared in order, with the rows of those that failed.
class Slots {
 public:
  explicit Slots(Progress& progress) : progress_(progress) {}

  // Returns false when `m` could not be prepared; its row says why.
  bool add(std::unique_ptr<Measurement> m, const std::string& kind, const std::string& precision) {
    progress_.step(m->name() + ": build");
    Slot slot;
    try {
      m->prepare();
    } catch (const DeviceError& e) {
      // A mode this device cannot run (reference without fp64) is not a failure of the run.
      slot.ok = false;
      slot.failed.error = std::string("skipped: ") + e.what();
    } catch (const std::exception& e) {
      slot.ok = false;
      slot.failed.error = e.what();
      failed_ = true;
      std::cerr << "clshade-bench: " << m->name() << ": " << e.what() << "\n";
    }
    if (!slot.ok) {
      slot.failed.name = m->name();
      slot.failed.kind = kind;
      slot.failed.precision = precision;
    }
    const bool ok = slot.ok;
    slot.m = std::move(m);
    slots_.push_back(std::move(slot));
    return ok;
  }

  // Warm-up and timed rounds: each round runs every measurement still standing, in order.
  void run_rounds(int warmup, int repetitions) {
    const int rounds = warmup + repetitions;
    for (int round = 0; round < rounds; ++round) {
      const bool timed = round >= warmup;
      const std::string what =
          timed ? ": run " + std::to_string(round - warmup + 1) + "/" + std::to_string(repetitions)
                : ": warm-up";
      for (Slot& slot : slots_) {
        if (!slot.ok) continue;
        progress_.step(slot.m->name() + what);
        try {
          slot.m->run(timed, round == rounds - 1);
        } catch (const std::exception& e) {
          slot.ok = false;
          slot.failed = slot.m->result();
          slot.failed.kernel.reset();
          slot.failed.end_to_end.reset();
          slot.failed.accuracy.reset();
          slot.failed.error = e.what();
          failed_ = true;
          std::cerr << "clshade-bench: " << slot.m->name() << ": " << e.what() << "\n";
        }
      }
    }
  }

  std::vector<Result> rows() const {
    std::vector<Result> rows;
    for (const Slot& slot : slots_) rows.push_back(slot.ok ? slot.m->result() : slot.failed);
    return rows;
  }

  bool failed() const { return failed_; }

 private:
  struct Slot {
    std::unique_ptr<Measurement> m;
    Result failed;  // the row when preparing or running it failed
    bool ok = true;
  };
  Progress& progress_;
  std::vector<Slot> slots_;
  bool failed_ = false;
};

// The Python package against the C++ call it makes (python_api.hpp), unculled and precise.
bool wants_python_rows(const Options& opt) {
  return !opt.cull_threshold && std::any_of(opt.modes.begin(), opt.modes.end(),
                                            [](const Mode& m) { return m.name == "precise"; });
}

// Prepares every measurement: each mode in its picked shape and then the other shape, the peers,
// the Python API rows and the roofline.
void add_measurements(Slots& slots, Context& context, const Workload& w, const Options& opt,
                      Progress& progress, bool python_rows) {
  const int rounds = opt.warmup + opt.repetitions;
  for (const Mode& mode : opt.modes) {
    auto primary = make_clshade_measurement(context, w, mode, KernelShape::Auto);
    Measurement* p = primary.get();
    if (!slots.add(std::move(primary), "clshade", mode.name)) continue;
    const KernelShape other =
        picked_shape(*p) == "vector" ? KernelShape::Scalar : KernelShape::Vector;
    slots.add(make_clshade_measurement(context, w, mode, other), "clshade", mode.name);
  }
  if (opt.peers) {
    PeerOptions peer_options;
    peer_options.python = opt.python;
    auto peers = make_peer_measurements(context, w, peer_options);
    progress.add_steps(peers.size() * (1 + static_cast<std::size_t>(rounds)));
    for (auto& m : peers) slots.add(std::move(m), "peer", "");
  }
  if (python_rows) {
    auto rows = make_python_api_measurements(context, w,
                                             opt.python_api.empty() ? opt.python : opt.python_api);
    progress.add_steps(rows.size() * (1 + static_cast<std::size_t>(rounds)));
    for (auto& m : rows) slots.add(std::move(m), "clshade", "precise");
  }
  for (auto& m : make_roofline_measurements(context)) slots.add(std::move(m), "roofline", "");
}

// What fast can and cannot save at this exponent, said where the figures are; and that half
// storage which changes no output bit is not in effect.
void add_row_notes(std::vector<Result>& rows, const Options& opt) {
  const bool integer_shininess =
      opt.shininess == std::floor(opt.shininess) && opt.shininess <= 256.0f;
  for (Result& r : rows) {
    if (r.kind != "clshade" || r.precision != "fast") continue;
    // The library fits a non-integer shininess from about 11 on for fast, from about 20 on for
    // precise, by polynomials of degree 3 to 5 (host/lib/power_fit.hpp).
    if (!integer_shininess && opt.shininess >= 20.0f && opt.shininess < 512.0f) {
      r.notes.push_back(
          "at a non-integer shininess p = n + f from about 20 to 512 fast and precise both take "
          "x^n by squaring times a polynomial the host fitted to x^f (fast's within 2^-12, a "
          "cubic from about 22 on; precise's within 2^-17 beyond the squarings, of degree 5 "
          "from about 20, 4 from about 26, 3 from about 45); fast then saves only the "
          "attenuation reciprocal's Newton step and any terms its fit has fewer, as at the "
          "integer p = n");
      continue;
    }
    if (!integer_shininess && opt.shininess >= 11.0f && opt.shininess < 512.0f) {
      r.notes.push_back(
          "at a non-integer shininess p = n + f from about 11 to 20 fast takes x^n by squaring "
          "times a polynomial of degree 4 or 5 the host fitted to x^f (2^-12 relative where "
          "x^p >= 2^-20), where precise takes exp2(p log2 x); the rest of the light's "
          "arithmetic is precise's but for the attenuation reciprocal's Newton step, so fast "
          "cannot be faster than at the integer p = n");
      continue;
    }
    if (!integer_shininess) {
      r.notes.push_back(
          "at a non-integer shininess below about 11 or from 512 on fast saves the length of "
          "its exp2 and log2 polynomials, which are the shortest that keep its bound (x^p's "
          "relative error reaches 6.4e-4 of the 1e-3 allowed, at p = 1000.7: "
          "tests/math_test.cpp); the rest of the light's arithmetic is precise's");
      continue;
    }
    r.notes.push_back(
        "at an integer shininess every mode raises x to it by the same exact repeated squaring "
        "and refines the same hardware estimate of 1/sqrt by a Newton step (without it, the "
        "direction's error times the exponent leaves fast's bound); fast saves only the "
        "attenuation reciprocal's Newton step where the device has the estimate (x86: two "
        "multiply-adds of a light's three dozen; elsewhere both modes divide), so it cannot be "
        "made much cheaper at this exponent");
  }
  for (const auto& [half, full] :
       {std::pair<std::string, std::string>{"precise+half", "precise"}, {"fast+half", "fast"}}) {
    const Result* h = nullptr;
    const Result* f = nullptr;
    for (const Result& r : rows) {
      if (r.name == "clshade " + half && r.error.empty()) h = &r;
      if (r.name == "clshade " + full && r.error.empty()) f = &r;
    }
    if (!h || !f || h->output_hash != f->output_hash) continue;
    for (Result& r : rows) {
      if (r.precision == half)
        r.notes.push_back("outputs are bit-identical to " + full +
                          ": half_storage is not in effect, so the byte count (18 B/sample) "
                          "overstates the bandwidth");
    }
  }
}

// Each row's rates from its times, and its speedup over every peer.
void derive_row_rates(std::vector<Result>& rows, const RunShape& s, const Roofline& roof) {
  for (Result& r : rows) {
    if (r.kind == "roofline") continue;
    derive_rates(r, s.n, s.lights, s.fps, s.fpsl, roof);
    derive_cull_rates(r, s.n, s.lights);
  }
  for (Result& r : rows) {
    if (!r.sample_lights_per_s) continue;
    for (const Result& p : rows) {
      if (p.kind != "peer" || &p == &r || !p.sample_lights_per_s) continue;
      r.speedup_vs[p.name] = *r.sample_lights_per_s / *p.sample_lights_per_s;
    }
  }
}

void fill_run_header(Json& h, const DeviceInfo& dev, const std::string& cmdline, const Options& opt,
                     const RunShape& s, const Roofline& roof, double reference_seconds,
                     unsigned ref_threads) {
  h["tool"] = "clshade-bench";
  h["device"] = device_json(dev);
  h["driver"] = dev.driver_version;
  h["cpu_model"] = cpu_model();
  h["cpu_threads"] = std::thread::hardware_concurrency();
  h["command_line"] = cmdline;
  h["samples"] = s.n;
  h["peer_samples"] = s.peer_n;
  h["light_mix"] = opt.lights.describe();
  h["lights"] = {{"point", opt.lights.point},
                 {"spot", opt.lights.spot},
                 {"directional", opt.lights.directional}};
  h["light_count"] = s.lights;
  h["shininess"] = opt.shininess;
  h["specular_model"] = to_string(opt.specular_model);
  h["repetitions"] = opt.repetitions;
  h["warmup"] = opt.warmup;
  h["flops_per_sample_light"] = s.fpsl;
  h["flops_per_sample"] = s.fps;
  h["flop_formula"] = flop_formula_text();
  h["byte_formula"] = byte_formula_text();
  h["roofline"] = roofline_json(roof);
  h["reference_seconds"] = reference_seconds;
  h["reference_threads"] = ref_threads;
  h["openmp_threads"] = openmp_threads();
  h["cull_threshold"] = opt.cull_threshold ? Json(*opt.cull_threshold) : Json(nullptr);
  if (opt.cull_threshold) {
    h["cull_tile_size"] = opt.cull_tile_size;
    h["cull_rates"] =
        "clshade rows are shaded culled at cull_threshold; their sample_lights_per_s is samples x "
        "every light / median ShadeStats::total_seconds (whole Shader::shade calls, tiling and "
        "light lists included), kernel_sample_lights_per_s the same over the median kernel "
        "time; \"unculled\" holds the unculled run of the same row, measured in the same rounds; "
        "gflops_per_s and percent_of_roofline are null for culled rows; the peers are unculled";
  }
}

std::vector<Target> run_targets(const std::vector<Result>& rows, const Options& opt,
                                const Roofline& roof, bool python_rows) {
  std::vector<Target> targets = evaluate_targets(rows, opt, roof);
  if (python_rows)
    for (Target& t : python_api_targets(rows)) targets.push_back(std::move(t));
  if (opt.cull_threshold) {
    // The throughput targets are the unculled kernels'; a culled rate would meet them by
    // skipping lights.
    for (Target& t : targets) {
      t.value.reset();
      t.met.reset();
      t.description += " (not with --cull-threshold)";
    }
  }
  return targets;
}

int run(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  const double load_start = load_average();
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  const Scene scene = make_bench_scene(opt.lights, opt.shininess, opt.specular_model);
  const BenchSamples samples = make_bench_samples(opt.samples);
  const RunShape shape = run_shape(opt);

  // Steps: the reference, then per measurement its preparation and its runs (the peers' are
  // added once they are made).
  const std::size_t measurements = 2 * opt.modes.size() + (dev.has_fp64 ? 3 : 2);
  const int rounds = opt.warmup + opt.repetitions;
  Progress progress(1 + measurements * (1 + static_cast<std::size_t>(rounds)), true);

  progress.step("double reference on every sample");
  std::vector<double> reference(3 * shape.n);
  const unsigned ref_threads = std::max(1u, std::thread::hardware_concurrency());
  const double reference_seconds = compute_reference(scene, samples, reference.data(), ref_threads);
  const AccuracyChecker checker(reference.data(), reference.size());

  SharedOutputs outputs;
  Workload w{scene,      samples, shape.peer_n,       checker,
             opt.device, outputs, opt.cull_threshold, opt.cull_tile_size};
  Slots slots(progress);
  const bool python_rows = wants_python_rows(opt);
  add_measurements(slots, context, w, opt, progress, python_rows);
  slots.run_rounds(opt.warmup, opt.repetitions);

  std::vector<Result> rows = slots.rows();
  add_row_notes(rows, opt);
  progress.finish();
  const Roofline roof = roofline_from(rows);
  derive_row_rates(rows, shape, roof);

  RunInfo info;
  fill_run_header(info.header, dev, cmdline, opt, shape, roof, reference_seconds, ref_threads);
  info.targets = run_targets(rows, opt, roof, python_rows);
  emit_run(std::cout, info, rows, opt.json, opt.csv, seconds_since(t_start), load_start,
           print_table);
  return slots.failed() ? 1 : 0;
}

}  // namespace
}  // namespace clshade::bench

int main(int argc, char** argv) {
  using namespace clshade::bench;
  Options opt;
  try {
    opt = parse_options(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const UsageError& e) {
    std::cerr << "clshade-bench: " << e.what() << "\n(see clshade-bench --help)\n";
    return 2;
  }
  if (opt.help) {
    std::cout << usage_text();
    return 0;
  }
  try {
    if (opt.specialisation) return run_specialisation(opt, command_line(argc, argv));
    if (opt.culling) return run_culling(opt, command_line(argc, argv));
    return run(opt, command_line(argc, argv));
  } catch (const clshade::InputError& e) {
    std::cerr << "clshade-bench: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "clshade-bench: error: " << e.what() << "\n";
    return 1;
  }
}
