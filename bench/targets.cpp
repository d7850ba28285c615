// The main run's targets: the throughput targets on the bench scene's defaults, the bandwidth
// target on one directional light, and the comparisons with the peers.
#include "targets.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "measure.hpp"

namespace clshade::bench {
namespace {

const Result* find_row(const std::vector<Result>& rows, const std::string& name) {
  for (const Result& r : rows)
    if (r.name == name && r.error.empty()) return &r;
  return nullptr;
}

std::optional<double> rate(const Result* r) {
  if (!r || !r->sample_lights_per_s) return std::nullopt;
  return *r->sample_lights_per_s;
}

std::optional<double> ratio(std::optional<double> a, std::optional<double> b) {
  if (!a || !b || *b <= 0.0) return std::nullopt;
  return *a / *b;
}

Target at_least(std::string name, std::string description, std::optional<double> value,
                double threshold, std::string unit) {
  Target t{std::move(name), std::move(description), value, threshold, std::move(unit), {}};
  if (value) t.met = *value >= threshold;
  return t;
}

std::optional<double> giga(std::optional<double> v) {
  if (!v) return std::nullopt;
  return *v * 1e-9;
}

// The throughput targets and the bandwidth target.
void add_throughput_targets(std::vector<Target>& t, const std::vector<Result>& rows,
                            const Options& opt, const Roofline& roof) {
  const Result* precise = find_row(rows, "clshade precise");
  const Result* fast = find_row(rows, "clshade fast");
  const Result* scalar = find_row(rows, kScalarReferencePeer);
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
  t.push_back(at_least("precise_throughput", "precise >= 1.5 G sample-lights/s" + scene_note,
                       only_default(giga(rate(precise))), 1.5, "G s-l/s"));
  t.push_back(at_least("precise_vs_scalar_reference",
                       "precise >= 25x the single-threaded scalar reference" + scene_note,
                       only_default(ratio(rate(precise), rate(scalar))), 25.0, "x"));
  t.push_back(at_least("fast_throughput", "fast >= 2.5 G sample-lights/s" + scene_note,
                       only_default(giga(rate(fast))), 2.5, "G s-l/s"));
  t.push_back(at_least("fast_vs_precise", "fast >= 2x precise" + scene_note,
                       only_default(ratio(rate(fast), rate(precise))), 2.0, "x"));
  // Only one directional light makes the kernel memory-bound enough for this to be the test.
  std::optional<double> bw_share;
  const bool one_directional =
      opt.lights.directional == 1 && opt.lights.point == 0 && opt.lights.spot == 0;
  if (one_directional && precise && precise->gbytes_per_s && roof.stream_bytes_per_s > 0)
    bw_share = 100.0 * *precise->gbytes_per_s * 1e9 / roof.stream_bytes_per_s;
  t.push_back(at_least("directional_precise_bandwidth",
                       one_directional
                           ? "one directional light: precise >= 60% of streaming bandwidth"
                           : "one directional light: precise >= 60% of stream BW "
                             "(needs --lights directional=1)",
                       bw_share, 60.0, "%"));
}

// Against the peers a performance-minded user would write instead, measured in the same
// rounds (docs/PERFORMANCE.md). An integer shininess is compared with the peers' repeated
// squaring, any other with Halide's pow. On the bench scene's light mix, any exponent.
void add_peer_targets(std::vector<Target>& t, const std::vector<Result>& rows, const Options& opt) {
  const Result* precise = find_row(rows, "clshade precise");
  const Result* fast = find_row(rows, "clshade fast");
  const Options defaults;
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
    t.push_back(at_least("precise_vs_squaring_peers",
                         "integer shininess: precise >= 1.25x the faster of Halide's and Dr.Jit's "
                         "squaring peers",
                         on_mix(ratio(rate(precise), best_peer)), 1.25, "x"));
    t.push_back(at_least("fast_vs_precise_integer", "integer shininess: fast >= 1.3x precise",
                         on_mix(ratio(rate(fast), rate(precise))), 1.3, "x"));
  } else {
    t.push_back(at_least(
        "precise_vs_halide_pow", "non-integer shininess: precise >= 1.25x Halide's pow peer",
        on_mix(ratio(rate(precise), rate(find_row(rows, "Halide pow")))), 1.25, "x"));
    t.push_back(at_least("fast_vs_precise_pow", "non-integer shininess: fast >= 1.6x precise",
                         on_mix(ratio(rate(fast), rate(precise))), 1.6, "x"));
  }
  std::optional<double> e2e;
  if (precise && precise->kernel && precise->end_to_end && precise->end_to_end->median > 0)
    e2e = precise->kernel->median / precise->end_to_end->median;
  t.push_back(at_least("precise_end_to_end_vs_kernel",
                       "precise: a whole Shader::shade call >= 0.85x the kernel-time rate",
                       on_mix(e2e), 0.85, "x"));
}

}  // namespace

std::vector<Target> evaluate_targets(const std::vector<Result>& rows, const Options& opt,
                                     const Roofline& roof) {
  std::vector<Target> t;
  add_throughput_targets(t, rows, opt, roof);
  add_peer_targets(t, rows, opt);
  return t;
}

}  // namespace clshade::bench
