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
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

const Result* find_row(const std::vector<Result>& rows, const std::string& name) {
  for (const Result& r : rows)
    if (r.name == name && r.error.empty()) return &r;
  return nullptr;
}

std::vector<Target> evaluate_targets(const std::vector<Result>& rows, const Options& opt,
                                     const Roofline& roof) {
  const Result* precise = find_row(rows, "clshade precise");
  const Result* fast = find_row(rows, "clshade fast");
  const Result* scalar = find_row(rows, kScalarReferencePeer);
  auto rate = [](const Result* r) -> std::optional<double> {
    if (!r || !r->sample_lights_per_s) return std::nullopt;
    return *r->sample_lights_per_s;
  };
  auto ratio = [](std::optional<double> a, std::optional<double> b) -> std::optional<double> {
    if (!a || !b || *b <= 0.0) return std::nullopt;
    return *a / *b;
  };
  auto target = [](std::string name, std::string description, std::optional<double> value,
                   double threshold, std::string unit) {
    Target t{std::move(name), std::move(description), value, threshold, std::move(unit), {}};
    if (value) t.met = *value >= threshold;
    return t;
  };
  auto giga = [](std::optional<double> v) -> std::optional<double> {
    if (!v) return std::nullopt;
    return *v * 1e-9;
  };
  // The throughput targets are stated for the bench scene's defaults; another light mix or
  // specular model is a different workload, so there they are not measured.
  const Options defaults;
  const bool default_scene =
      opt.lights.point == defaults.lights.point && opt.lights.spot == defaults.lights.spot &&
      opt.lights.directional == defaults.lights.directional &&
      opt.specular_model == defaults.specular_model && opt.shininess == defaults.shininess;
  auto only_default = [&](std::optional<double> v) {
    return default_scene ? v : std::optional<double>{};
  };
  const std::string scene_note = default_scene ? "" : " (default scene only)";
  std::vector<Target> t;
  t.push_back(target("precise_throughput", "precise >= 1.5 G sample-lights/s" + scene_note,
                     only_default(giga(rate(precise))), 1.5, "G s-l/s"));
  t.push_back(target("precise_vs_scalar_reference",
                     "precise >= 25x the single-threaded scalar reference" + scene_note,
                     only_default(ratio(rate(precise), rate(scalar))), 25.0, "x"));
  t.push_back(target("fast_throughput", "fast >= 2.5 G sample-lights/s" + scene_note,
                     only_default(giga(rate(fast))), 2.5, "G s-l/s"));
  t.push_back(target("fast_vs_precise", "fast >= 2x precise" + scene_note,
                     only_default(ratio(rate(fast), rate(precise))), 2.0, "x"));
  // Only one directional light makes the kernel memory-bound enough for this to be the test.
  std::optional<double> bw_share;
  const bool one_directional =
      opt.lights.directional == 1 && opt.lights.point == 0 && opt.lights.spot == 0;
  if (one_directional && precise && precise->gbytes_per_s && roof.stream_bytes_per_s > 0)
    bw_share = 100.0 * *precise->gbytes_per_s * 1e9 / roof.stream_bytes_per_s;
  t.push_back(target("directional_precise_bandwidth",
                     one_directional
                         ? "one directional light: precise >= 60% of streaming bandwidth"
                         : "one directional light: precise >= 60% of stream BW "
                           "(needs --lights directional=1)",
                     bw_share, 60.0, "%"));

  // Against the peers a performance-minded user would write instead, measured in the same
  // rounds (docs/PERFORMANCE.md). An integer shininess is compared with the peers' repeated
  // squaring, any other with Halide's pow. On the bench scene's light mix, any exponent.
  const bool same_mix = opt.lights.point == defaults.lights.point &&
                        opt.lights.spot == defaults.lights.spot &&
                        opt.lights.directional == defaults.lights.directional &&
                        opt.specular_model == defaults.specular_model;
  const bool integer = opt.shininess == std::floor(opt.shininess) && opt.shininess <= 256.0f;
  auto on_mix = [&](std::optional<double> v) { return same_mix ? v : std::optional<double>{}; };
  if (integer) {
    std::optional<double> best_peer;
    for (const char* name : {"Halide squaring", "Dr.Jit squaring"}) {
      const std::optional<double> r = rate(find_row(rows, name));
      if (r && (!best_peer || *r > *best_peer)) best_peer = r;
    }
    t.push_back(target("precise_vs_squaring_peers",
                       "integer shininess: precise >= 1.25x the faster of Halide's and Dr.Jit's "
                       "squaring peers",
                       on_mix(ratio(rate(precise), best_peer)), 1.25, "x"));
    t.push_back(target("fast_vs_precise_integer", "integer shininess: fast >= 1.3x precise",
                       on_mix(ratio(rate(fast), rate(precise))), 1.3, "x"));
  } else {
    t.push_back(
        target("precise_vs_halide_pow", "non-integer shininess: precise >= 1.25x Halide's pow peer",
               on_mix(ratio(rate(precise), rate(find_row(rows, "Halide pow")))), 1.25, "x"));
    t.push_back(target("fast_vs_precise_pow", "non-integer shininess: fast >= 1.6x precise",
                       on_mix(ratio(rate(fast), rate(precise))), 1.6, "x"));
  }
  std::optional<double> e2e;
  if (precise && precise->kernel && precise->end_to_end && precise->end_to_end->median > 0)
    e2e = precise->kernel->median / precise->end_to_end->median;
  t.push_back(target("precise_end_to_end_vs_kernel",
                     "precise: a whole Shader::shade call >= 0.85x the kernel-time rate",
                     on_mix(e2e), 0.85, "x"));
  return t;
}

int run(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  const double load_start = load_average();
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  const Scene scene = make_bench_scene(opt.lights, opt.shininess, opt.specular_model);
  const BenchSamples samples = make_bench_samples(opt.samples);
  const std::size_t n = opt.samples;
  const unsigned lights = opt.lights.total();
  const std::size_t peer_n = std::min(n, std::max<std::size_t>(n / 16, 65536));
  const double fps = flops_per_sample(opt.specular_model);
  const double fpsl = flops_per_sample_light(opt.lights, opt.specular_model);

  // Steps: the reference, then per measurement its preparation and its runs (the peers' are
  // added once they are made).
  const std::size_t measurements = 2 * opt.modes.size() + (dev.has_fp64 ? 3 : 2);
  const int rounds = opt.warmup + opt.repetitions;
  Progress progress(1 + measurements * (1 + static_cast<std::size_t>(rounds)), true);

  progress.step("double reference on every sample");
  std::vector<double> reference(3 * n);
  const unsigned ref_threads = std::max(1u, std::thread::hardware_concurrency());
  const double reference_seconds = compute_reference(scene, samples, reference.data(), ref_threads);
  const AccuracyChecker checker(reference.data(), reference.size());

  SharedOutputs outputs;
  Workload w{
      scene, samples, peer_n, checker, opt.device, outputs, opt.cull_threshold, opt.cull_tile_size};
  struct Slot {
    std::unique_ptr<Measurement> m;
    Result failed;  // the row when preparing or running it failed
    bool ok = true;
  };
  std::vector<Slot> slots;
  bool failed = false;
  // Returns false when `m` could not be prepared; its row says why.
  auto add = [&](std::unique_ptr<Measurement> m, const std::string& kind,
                 const std::string& precision) {
    progress.step(m->name() + ": build");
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
      failed = true;
      std::cerr << "clshade-bench: " << m->name() << ": " << e.what() << "\n";
    }
    if (!slot.ok) {
      slot.failed.name = m->name();
      slot.failed.kind = kind;
      slot.failed.precision = precision;
    }
    const bool ok = slot.ok;
    slot.m = std::move(m);
    slots.push_back(std::move(slot));
    return ok;
  };
  for (const Mode& mode : opt.modes) {
    auto primary = make_clshade_measurement(context, w, mode, KernelShape::Auto);
    Measurement* p = primary.get();
    if (!add(std::move(primary), "clshade", mode.name)) continue;
    const KernelShape other =
        picked_shape(*p) == "vector" ? KernelShape::Scalar : KernelShape::Vector;
    add(make_clshade_measurement(context, w, mode, other), "clshade", mode.name);
  }
  if (opt.peers) {
    PeerOptions peer_options;
    peer_options.python = opt.python;
    auto peers = make_peer_measurements(context, w, peer_options);
    progress.add_steps(peers.size() * (1 + static_cast<std::size_t>(rounds)));
    for (auto& m : peers) add(std::move(m), "peer", "");
  }
  // The Python package against the C++ call it makes (python_api.hpp), unculled and precise.
  const bool python_rows =
      !opt.cull_threshold && std::any_of(opt.modes.begin(), opt.modes.end(),
                                         [](const Mode& m) { return m.name == "precise"; });
  if (python_rows) {
    auto rows = make_python_api_measurements(context, w,
                                             opt.python_api.empty() ? opt.python : opt.python_api);
    progress.add_steps(rows.size() * (1 + static_cast<std::size_t>(rounds)));
    for (auto& m : rows) add(std::move(m), "clshade", "precise");
  }
  for (auto& m : make_roofline_measurements(context)) add(std::move(m), "roofline", "");

  for (int round = 0; round < rounds; ++round) {
    const bool timed = round >= opt.warmup;
    const std::string what = timed ? ": run " + std::to_string(round - opt.warmup + 1) + "/" +
                                         std::to_string(opt.repetitions)
                                   : ": warm-up";
    for (Slot& slot : slots) {
      if (!slot.ok) continue;
      progress.step(slot.m->name() + what);
      try {
        slot.m->run(timed, round == rounds - 1);
      } catch (const std::exception& e) {
        slot.ok = false;
        slot.failed = slot.m->result();
        slot.failed.kernel.reset();
        slot.failed.end_to_end.reset();
        slot.failed.accuracy.reset();
        slot.failed.error = e.what();
        failed = true;
        std::cerr << "clshade-bench: " << slot.m->name() << ": " << e.what() << "\n";
      }
    }
  }

  std::vector<Result> rows;
  for (const Slot& slot : slots) rows.push_back(slot.ok ? slot.m->result() : slot.failed);
  // What fast can and cannot save at this exponent, said where the figures are.
  const bool integer_shininess =
      opt.shininess == std::floor(opt.shininess) && opt.shininess <= 256.0f;
  for (Result& r : rows) {
    if (r.kind != "clshade" || r.precision != "fast" || !integer_shininess) continue;
    r.notes.push_back(
        "at an integer shininess every mode raises x to it by the same exact repeated squaring; "
        "fast differs from precise only in the attenuation's reciprocal (the estimate without "
        "its Newton step), so it cannot be much faster than precise here");
  }
  // Half storage that changes no output bit is not in effect.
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
  progress.finish();
  const Roofline roof = roofline_from(rows);

  for (Result& r : rows) {
    if (r.kind == "roofline") continue;
    derive_rates(r, n, lights, fps, fpsl, roof);
    derive_cull_rates(r, n, lights);
  }
  for (Result& r : rows) {
    if (!r.sample_lights_per_s) continue;
    for (const Result& p : rows) {
      if (p.kind != "peer" || &p == &r || !p.sample_lights_per_s) continue;
      r.speedup_vs[p.name] = *r.sample_lights_per_s / *p.sample_lights_per_s;
    }
  }

  RunInfo info;
  Json& h = info.header;
  h["tool"] = "clshade-bench";
  h["device"] = device_json(dev);
  h["driver"] = dev.driver_version;
  h["cpu_model"] = cpu_model();
  h["cpu_threads"] = std::thread::hardware_concurrency();
  h["command_line"] = cmdline;
  h["samples"] = n;
  h["peer_samples"] = peer_n;
  h["light_mix"] = opt.lights.describe();
  h["lights"] = {{"point", opt.lights.point},
                 {"spot", opt.lights.spot},
                 {"directional", opt.lights.directional}};
  h["light_count"] = lights;
  h["shininess"] = opt.shininess;
  h["specular_model"] = to_string(opt.specular_model);
  h["repetitions"] = opt.repetitions;
  h["warmup"] = opt.warmup;
  h["flops_per_sample_light"] = fpsl;
  h["flops_per_sample"] = fps;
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
  info.targets = evaluate_targets(rows, opt, roof);
  if (python_rows)
    for (Target& t : python_api_targets(rows)) info.targets.push_back(std::move(t));
  if (opt.cull_threshold) {
    // The throughput targets are the unculled kernels'; a culled rate would meet them by
    // skipping lights.
    for (Target& t : info.targets) {
      t.value.reset();
      t.met.reset();
      t.description += " (not with --cull-threshold)";
    }
  }
  emit_run(std::cout, info, rows, opt.json, opt.csv, seconds_since(t_start), load_start,
           print_table);
  return failed ? 1 : 0;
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
