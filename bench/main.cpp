// clshade-bench: clshade's shading kernels in every precision mode, measured against peers and
// against the device's own roofline on one seeded workload. See docs/PERFORMANCE.md.
#include <algorithm>
#include <chrono>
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
#include "measure.hpp"
#include "options.hpp"
#include "peers/peers.hpp"
#include "report.hpp"
#include "roofline.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    return line.substr(line.find_first_not_of(" \t", colon + 1));
  }
  return "unknown";
}

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.find_first_of(" \t\"'") != std::string::npos) a = "'" + a + "'";
    s += (i ? " " : "") + a;
  }
  return s;
}

// The ground truth on every core: the reference is one function of each sample alone, so
// splitting the samples changes nothing in its output.
double compute_reference(const Scene& scene, const BenchSamples& samples, double* rgb,
                         unsigned threads) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = samples.count;
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  for (unsigned t = 0; t < threads; ++t) {
    const std::size_t first = n * t / threads, last = n * (t + 1) / threads;
    pool.emplace_back([&, t, first, last] {
      try {
        shade_reference(scene, samples.view(first, last - first), rgb + 3 * first);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  return seconds_since(t0);
}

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
  std::vector<Target> t;
  t.push_back(target("precise_throughput", "precise >= 1.5 G sample-lights/s", giga(rate(precise)),
                     1.5, "G s-l/s"));
  t.push_back(target("precise_vs_scalar_reference",
                     "precise >= 25x the single-threaded scalar reference",
                     ratio(rate(precise), rate(scalar)), 25.0, "x"));
  t.push_back(
      target("fast_throughput", "fast >= 2.5 G sample-lights/s", giga(rate(fast)), 2.5, "G s-l/s"));
  t.push_back(
      target("fast_vs_precise", "fast >= 2x precise", ratio(rate(fast), rate(precise)), 2.0, "x"));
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
  return t;
}

Json device_json(const DeviceInfo& d) {
  Json j;
  j["description"] = d.describe();
  j["platform"] = d.platform_name;
  j["name"] = d.device_name;
  j["driver_version"] = d.driver_version;
  j["device_version"] = d.device_version;
  j["opencl_c_version"] = d.opencl_c_version;
  j["compute_units"] = d.compute_units;
  j["has_fp64"] = d.has_fp64;
  j["preferred_vector_width_float"] = d.preferred_vector_width_float;
  j["global_memory_bytes"] = d.global_memory_bytes;
  return j;
}

int run(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  const Scene scene = make_bench_scene(opt.lights, opt.shininess, opt.specular_model);
  const BenchSamples samples = make_bench_samples(opt.samples);
  const std::size_t n = opt.samples;
  const unsigned lights = opt.lights.total();
  const std::size_t peer_n = std::min(n, std::max<std::size_t>(n / 16, 65536));
  const double fps = flops_per_sample(opt.specular_model);
  const double fpsl = flops_per_sample_light(opt.lights, opt.specular_model);

  Progress progress(1 + roofline_steps(opt.repetitions, opt.warmup) +
                        opt.modes.size() * mode_steps(opt.repetitions, opt.warmup) +
                        (opt.peers ? peer_steps(opt.repetitions, opt.warmup) : 0),
                    true);

  progress.step("double reference on every sample");
  std::vector<double> reference(3 * n);
  const unsigned ref_threads = std::max(1u, std::thread::hardware_concurrency());
  const double reference_seconds = compute_reference(scene, samples, reference.data(), ref_threads);
  const AccuracyChecker checker(reference.data(), reference.size());

  const Roofline roof = measure_roofline(context, opt.repetitions, opt.warmup, progress);

  Workload w{scene, samples, peer_n, checker, opt.repetitions, opt.warmup, opt.device, progress};
  std::vector<Result> rows;
  bool failed = false;
  std::map<std::string, std::uint64_t> hashes;
  for (const Mode& mode : opt.modes) {
    KernelShape other = KernelShape::Scalar;
    for (KernelShape shape : {KernelShape::Auto, KernelShape::Scalar}) {
      if (shape != KernelShape::Auto) shape = other;
      Result r;
      try {
        std::uint64_t hash = 0;
        r = run_clshade_mode(context, w, mode, shape, shape == KernelShape::Auto ? &hash : nullptr);
        if (shape == KernelShape::Auto) {
          hashes[mode.name] = hash;
          other = r.shape == "vector" ? KernelShape::Scalar : KernelShape::Vector;
        }
      } catch (const DeviceError& e) {
        // A mode this device cannot run (reference without fp64) is not a failure of the run.
        r = Result{};
        r.name = "clshade " + mode.name;
        r.kind = "clshade";
        r.precision = mode.name;
        r.error = std::string("skipped: ") + e.what();
        rows.push_back(r);
        break;
      } catch (const std::exception& e) {
        r = Result{};
        r.name = "clshade " + mode.name + (shape == KernelShape::Auto ? "" : " (other shape)");
        r.kind = "clshade";
        r.precision = mode.name;
        r.error = e.what();
        failed = true;
        std::cerr << "clshade-bench: " << r.name << ": " << e.what() << "\n";
      }
      rows.push_back(r);
      if (!r.error.empty()) break;
    }
  }
  // Half storage that changes no output bit is not in effect.
  for (const auto& [half, full] :
       {std::pair<std::string, std::string>{"precise+half", "precise"}, {"fast+half", "fast"}}) {
    if (!hashes.count(half) || !hashes.count(full) || hashes[half] != hashes[full]) continue;
    for (Result& r : rows) {
      if (r.precision == half)
        r.notes.push_back("outputs are bit-identical to " + full +
                          ": half_storage is not in effect, so the byte count (18 B/sample) "
                          "overstates the bandwidth");
    }
  }

  if (opt.peers) {
    for (Result& r : run_peers(context, w)) {
      if (!r.error.empty()) {
        failed = true;
        std::cerr << "clshade-bench: " << r.name << ": " << r.error << "\n";
      }
      rows.push_back(r);
    }
  }
  for (const Result& r : roof.rows) rows.push_back(r);
  progress.finish();

  for (Result& r : rows)
    if (r.kind != "roofline") derive_rates(r, n, lights, fps, fpsl, roof);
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
  h["roofline"] = {{"fp32_gflops_per_s", roof.fp32_flops_per_s * 1e-9},
                   {"fp64_gflops_per_s", roof.fp64_flops_per_s * 1e-9},
                   {"stream_gbytes_per_s", roof.stream_bytes_per_s * 1e-9},
                   {"bound",
                    "min(peak FMA rate / flops, streaming bandwidth / bytes); "
                    "rates from median runs"}};
  h["reference_seconds"] = reference_seconds;
  h["reference_threads"] = ref_threads;
  h["openmp_threads"] = openmp_threads();
  info.targets = evaluate_targets(rows, opt, roof);
  h["run_seconds"] = seconds_since(t_start);

  if (opt.json) {
    std::cout << to_json(info, rows).dump(2) << "\n";
  } else if (opt.csv) {
    print_csv(std::cout, rows);
  } else {
    print_table(std::cout, info, rows);
    std::cout << "\nrun time " << h["run_seconds"].get<double>() << " s\n";
  }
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
    return run(opt, command_line(argc, argv));
  } catch (const clshade::InputError& e) {
    std::cerr << "clshade-bench: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "clshade-bench: error: " << e.what() << "\n";
    return 1;
  }
}
