// clshade-bench --culling: the demo G-buffer's images and generated light sets, each group of
// culled and unculled calls timed in the same rounds, and the study's targets and header.
#include "culling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "bench_scene.hpp"
#include "clshade/clshade.hpp"
#include "clshade/demo.hpp"
#include "cull_compare.hpp"
#include "list_build.hpp"
#include "machine.hpp"
#include "measure.hpp"
#include "report.hpp"
#include "timing.hpp"

namespace clshade::bench {
namespace {

using Json = nlohmann::ordered_json;

// The table's thresholds, in output units: 1/256 is about one 8-bit code of a mid-grey.
const std::vector<double> kTableThresholds = {1.0 / 256, 1.0 / 1024, 1.0 / 4096, 1.0 / 16384,
                                              1.0 / 65536};

// Lights fill the demo geometry's extent (host/lib/demo_gbuffer.cpp): its ground square of half
// size 8, from just above the ground to above the tallest sphere (whose top is at y = 2).
constexpr float kGroundHalfSize = 8.0f;
constexpr float kLightLow = 0.25f, kLightHigh = 3.0f;
constexpr std::uint64_t kLightSeed = 0x6c6967687473ull;  // "lights"
// Inverse-square style, finite at the light: 1 / (1 + d^2).
const Vec3 kAttenuation{1.0f, 0.0f, 1.0f};
// Each light's range is the scale times its own factor in [0.5, 1.5]: ranges vary as in a real
// scene, and the scale is chosen for the reach.
constexpr float kRangeFactorLow = 0.5f, kRangeFactorHigh = 1.5f;
// Colour levels that keep the images around mid-grey: the ranged lights each at this level;
// the unranged sets at this total over all their lights, so a sample's light is about the same
// at every count and a threshold means the same fraction of it.
constexpr float kRangedColour = 0.4f;
constexpr float kUnrangedTotalColour = 200.0f;
// Samples the range scale is solved on; the reach is then measured on every sample.
constexpr std::size_t kReachSubsample = 4096;
// The probe that builds and first dispatches each configuration: whole rows from the middle of
// the image (the top rows are background), at least this many samples.
constexpr std::size_t kProbeSamples = 1024;

// `count` lights, alternately point and spot, from one seeded stream: every light draws the
// same numbers whatever its type, so the first n lights of every count are the same lights.
// range_scale > 0 gives light i the range range_scale * factor_i; 0 leaves every range 0.
std::vector<Light> make_lights(unsigned count, float colour, float range_scale) {
  Rng rng(kLightSeed);
  std::vector<Light> lights;
  lights.reserve(count);
  for (unsigned i = 0; i < count; ++i) {
    Light l;
    l.type = i % 2 ? LightType::Spot : LightType::Point;
    l.position =
        Vec3{rng.uniform(-kGroundHalfSize, kGroundHalfSize), rng.uniform(kLightLow, kLightHigh),
             rng.uniform(-kGroundHalfSize, kGroundHalfSize)};
    l.color = Vec3{colour * rng.uniform(0.5f, 1.0f), colour * rng.uniform(0.5f, 1.0f),
                   colour * rng.uniform(0.5f, 1.0f)};
    l.attenuation = kAttenuation;
    // Spots look down, tilted by up to about 30 degrees.
    const Vec3 tilt{rng.uniform(-0.6f, 0.6f), -1.0f, rng.uniform(-0.6f, 0.6f)};
    const float cutoff = rng.uniform(30.0f, 60.0f);
    // Integer exponents, which the kernels raise by repeated squaring, as most scenes do.
    const float exponent = std::floor(rng.uniform(2.0f, 17.0f));
    const float factor = rng.uniform(kRangeFactorLow, kRangeFactorHigh);
    if (l.type == LightType::Spot) {
      l.direction = tilt;
      l.cutoff = cutoff;
      l.exponent = exponent;
    }
    l.range = range_scale * factor;
    lights.push_back(l);
  }
  return lights;
}

// The default scene's materials, eye and ambient (the G-buffer's material indices refer to
// them) with `lights` instead of its own.
Scene demo_scene(std::vector<Light> lights) {
  SceneDesc d = embedded_scene("default").desc();
  d.lights = std::move(lights);
  return Scene(std::move(d));
}

struct Image {
  int width = 0, height = 0;
  GBuffer g;
  std::vector<std::size_t> shaded;  // indices of the samples with mask 1

  std::string size() const { return std::to_string(width) + "x" + std::to_string(height); }
  Samples view() const { return g.samples.view(); }
  // Rows [first, first + rows) as samples of their own.
  Samples rows(int first, int rows) const {
    const SampleBuffer& s = g.samples;
    const std::size_t o = static_cast<std::size_t>(first) * width;
    const std::size_t n = static_cast<std::size_t>(rows) * width;
    Samples v;
    v.positions = Vec3Input::planar(s.px.data() + o, s.py.data() + o, s.pz.data() + o, n);
    v.normals = Vec3Input::planar(s.nx.data() + o, s.ny.data() + o, s.nz.data() + o, n);
    v.material_u32 = s.material.data() + o;
    v.material_count = n;
    v.mask = s.mask.data() + o;
    v.mask_count = n;
    return v;
  }
};

Image demo_image(int width, int height) {
  Image im;
  im.width = width;
  im.height = height;
  im.g = render_demo_gbuffer(width, height, embedded_scene("default").eye());
  for (std::size_t i = 0; i < im.g.samples.size(); ++i)
    if (im.g.samples.mask[i]) im.shaded.push_back(i);
  return im;
}

// The range scale at which, on average, `reach` lights are within range of a sample of an
// evenly spaced subsample. Light i reaches a sample at distance d when d < scale * factor_i, so
// the count at a scale is the number of ratios d / factor_i below it, and the scale is the
// (reach * subsample)-th smallest ratio.
float range_scale_for_reach(const std::vector<Light>& unit_range_lights, const Image& im,
                            double reach) {
  const std::vector<std::size_t>& shaded = im.shaded;
  const std::size_t step = std::max<std::size_t>(1, shaded.size() / kReachSubsample);
  std::vector<float> ratios;
  std::size_t samples = 0;
  const SampleBuffer& s = im.g.samples;
  for (std::size_t k = 0; k < shaded.size(); k += step, ++samples) {
    const std::size_t i = shaded[k];
    for (const Light& l : unit_range_lights) {
      const double dx = s.px[i] - l.position[0], dy = s.py[i] - l.position[1],
                   dz = s.pz[i] - l.position[2];
      ratios.push_back(static_cast<float>(std::sqrt(dx * dx + dy * dy + dz * dz) / l.range));
    }
  }
  if (samples == 0) return 1.0f;
  const std::size_t k =
      std::min(ratios.size() - 1,
               static_cast<std::size_t>(std::llround(reach * static_cast<double>(samples))));
  std::nth_element(ratios.begin(), ratios.begin() + k, ratios.end());
  return ratios[k];
}

struct Reach {
  double mean = 0.0;
  std::size_t min = 0, max = 0;
  double seconds = 0.0;
};

// The reference distance test: for every shaded sample, the lights with |p - light| < range,
// in double, every pair tested.
Reach measure_reach(const std::vector<Light>& lights, const Image& im) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> lx, ly, lz, r2;
  for (const Light& l : lights) {
    if (l.type == LightType::Directional || l.range <= 0.0f) continue;
    lx.push_back(l.position[0]);
    ly.push_back(l.position[1]);
    lz.push_back(l.position[2]);
    r2.push_back(static_cast<double>(l.range) * l.range);
  }
  const SampleBuffer& s = im.g.samples;
  const std::vector<std::size_t>& shaded = im.shaded;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::size_t> sum(threads, 0), lo(threads, SIZE_MAX), hi(threads, 0);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      const std::size_t first = shaded.size() * t / threads,
                        last = shaded.size() * (t + 1) / threads;
      for (std::size_t k = first; k < last; ++k) {
        const std::size_t i = shaded[k];
        const double x = s.px[i], y = s.py[i], z = s.pz[i];
        std::size_t n = 0;
        for (std::size_t j = 0; j < lx.size(); ++j) {
          const double dx = x - lx[j], dy = y - ly[j], dz = z - lz[j];
          n += dx * dx + dy * dy + dz * dz < r2[j] ? 1 : 0;
        }
        sum[t] += n;
        lo[t] = std::min(lo[t], n);
        hi[t] = std::max(hi[t], n);
      }
    });
  }
  for (auto& th : pool) th.join();
  Reach r;
  std::size_t total = 0;
  r.min = SIZE_MAX;
  for (unsigned t = 0; t < threads; ++t) {
    total += sum[t];
    r.min = std::min(r.min, lo[t]);
    r.max = std::max(r.max, hi[t]);
  }
  if (shaded.empty()) r.min = 0;
  r.mean = shaded.empty() ? 0.0 : static_cast<double>(total) / shaded.size();
  r.seconds = seconds_since(t0);
  return r;
}

// One light set on one image: the unculled run and a culled run per threshold, in the same
// rounds. The unculled run is measured once and stands beside every culled row.
struct Group {
  std::string part;       // "target" or "table"
  std::string light_set;  // "ranged" or "unranged"
  unsigned light_count = 0;
  const Image* image = nullptr;
  std::unique_ptr<Scene> scene;
  std::vector<double> thresholds;
  std::optional<double> reached;  // the distance test's mean, ranged sets
  // Also time the unculled call on the shaded samples alone: the unculled kernel shades the
  // background too and masks it at the end, which the culled path, tiling only shaded samples,
  // never does; this baseline separates that from what the light lists save.
  bool shaded_only_baseline = false;
};

struct Runs {
  ShadeOptions options;
  std::vector<double> kernel, total, cull;
  ShadeStats last;
};

// The group's calls: the unculled one, one per threshold, and the unculled one on the shaded
// samples alone where the group has that baseline.
struct GroupRuns {
  Runs unculled;
  std::vector<Runs> culled;
  Runs shaded_only;
};

GroupRuns group_runs(const Group& g, const Mode& mode, const Options& opt) {
  const Image& im = *g.image;
  ShadeOptions base;
  base.precision = mode.precision;
  base.half_storage = mode.half_storage;
  base.specialise = Specialise::Always;
  base.image_width = static_cast<std::size_t>(im.width);
  base.cull_tile_size = opt.cull_tile_size;
  GroupRuns runs;
  runs.unculled.options = base;
  runs.culled.resize(g.thresholds.size());
  for (std::size_t i = 0; i < runs.culled.size(); ++i) {
    runs.culled[i].options = base;
    runs.culled[i].options.cull_threshold = g.thresholds[i];
  }
  runs.shaded_only.options = base;
  return runs;
}

std::string group_label(const Group& g) {
  return g.light_set + " " + std::to_string(g.light_count);
}

// Builds and first dispatches every configuration on the probe rows, out of the timed runs.
void build_configurations(Shader& shader, const Group& g, const GroupRuns& runs,
                          Progress& progress) {
  const Image& im = *g.image;
  progress.step(group_label(g) + ": builds");
  const int rows =
      static_cast<int>(std::min<std::size_t>(im.height, (kProbeSamples + im.width - 1) / im.width));
  const Samples probe = im.rows((im.height - rows) / 2, rows);
  std::vector<float> out(3 * probe.size());
  Outputs o;
  o.rgb = out;
  shader.shade(*g.scene, probe, o, runs.unculled.options);
  for (const Runs& c : runs.culled) shader.shade(*g.scene, probe, o, c.options);
}

// The image's shaded samples alone, background removed.
SampleBuffer shaded_samples_only(const Image& im) {
  SampleBuffer shaded_only;
  const SampleBuffer& s = im.g.samples;
  shaded_only.resize(im.shaded.size());
  shaded_only.material.resize(im.shaded.size());
  for (std::size_t k = 0; k < im.shaded.size(); ++k) {
    const std::size_t i = im.shaded[k];
    shaded_only.px[k] = s.px[i];
    shaded_only.py[k] = s.py[i];
    shaded_only.pz[k] = s.pz[i];
    shaded_only.nx[k] = s.nx[i];
    shaded_only.ny[k] = s.ny[i];
    shaded_only.nz[k] = s.nz[i];
    shaded_only.material[k] = s.material[i];
  }
  return shaded_only;
}

// The warm-up and timed rounds of every call; returns each threshold's culled output against
// the unculled one on the last round.
std::vector<CullDiff> time_group(Shader& shader, const Group& g, const Mode& mode,
                                 const Options& opt, Progress& progress, GroupRuns& runs) {
  const Image& im = *g.image;
  const std::size_t n = im.g.samples.size();
  const Samples samples = im.view();
  const std::string label = group_label(g);
  const SampleBuffer shaded_only =
      g.shaded_only_baseline ? shaded_samples_only(im) : SampleBuffer{};
  std::vector<float> shaded_only_rgb(3 * shaded_only.size());
  Outputs so;
  so.rgb = shaded_only_rgb;
  std::vector<float> unculled_rgb(3 * n), culled_rgb(3 * n);
  Outputs uo, co;
  uo.rgb = unculled_rgb;
  co.rgb = culled_rgb;
  const double p = largest_exponent(*g.scene);
  std::vector<CullDiff> diffs(runs.culled.size());
  const int rounds = opt.warmup + opt.repetitions;
  for (int round = 0; round < rounds; ++round) {
    const bool timed = round >= opt.warmup;
    const std::string what = timed ? " run " + std::to_string(round - opt.warmup + 1) + "/" +
                                         std::to_string(opt.repetitions)
                                   : " warm-up";
    auto run = [&](Runs& r, const Outputs& o, const std::string& name, const Samples& in) {
      progress.step(label + " " + name + what);
      r.last = shader.shade(*g.scene, in, o, r.options);
      if (!timed) return;
      r.kernel.push_back(kernel_seconds(r.last));
      r.total.push_back(r.last.total_seconds);
      r.cull.push_back(r.last.cull_seconds);
    };
    run(runs.unculled, uo, "unculled", samples);
    if (g.shaded_only_baseline)
      run(runs.shaded_only, so, "unculled, shaded samples only", shaded_only.view());
    for (std::size_t i = 0; i < runs.culled.size(); ++i) {
      run(runs.culled[i], co, "T=" + std::to_string(g.thresholds[i]), samples);
      if (round == rounds - 1)
        diffs[i] = compare_culled(culled_rgb.data(), unculled_rgb.data(), 3 * n, g.thresholds[i],
                                  mode.precision, mode.half_storage, p, im.g.samples.mask.data());
    }
  }
  return diffs;
}

// The row of threshold i, with the unculled figures beside it.
Result culled_row(const Group& g, const Mode& mode, const GroupRuns& runs, std::size_t i,
                  const CullDiff& diff) {
  const Image& im = *g.image;
  const Runs& c = runs.culled[i];
  Result r;
  r.kind = "clshade";
  r.precision = mode.name;
  r.vector_width = c.last.vector_width;
  r.shape = c.last.vector_width > 1 ? "vector" : "scalar";
  r.samples_timed = im.g.samples.size();
  CullFigures& f = r.cull.emplace();
  f.part = g.part;
  f.light_set = g.light_set;
  f.light_count = g.light_count;
  f.image = im.size();
  f.reached_lights_per_sample = g.reached;
  f.threshold = g.thresholds[i];
  f.tiles = c.last.tiles;
  f.mean_lights = c.last.mean_lights;
  f.bound = c.last.cull_bound;
  f.unculled_mean_lights = runs.unculled.last.mean_lights;
  f.diff = diff;
  if (!c.kernel.empty()) {
    r.kernel = Summary::of(c.kernel);
    r.end_to_end = Summary::of(c.total);
    f.cull_seconds = Summary::of(c.cull);
    f.unculled_kernel = Summary::of(runs.unculled.kernel);
    f.unculled_end_to_end = Summary::of(runs.unculled.total);
    if (g.shaded_only_baseline) {
      f.shaded_only_kernel = Summary::of(runs.shaded_only.kernel);
      f.shaded_only_end_to_end = Summary::of(runs.shaded_only.total);
    }
  }
  r.name = "clshade " + mode.name + " " + g.part + " " + group_label(g) + " T=" +
           (f.threshold == 0.0 ? std::string("0")
                               : "1/" + std::to_string(std::lround(1.0 / f.threshold)));
  derive_cull_rates(r, im.shaded.size(), g.light_count);
  return r;
}

// Runs the group and returns its culled rows. Throws when a configuration fails.
std::vector<Result> run_group(Context& context, const Group& g, const Mode& mode,
                              const Options& opt, Progress& progress) {
  Shader shader(context);
  GroupRuns runs = group_runs(g, mode, opt);
  build_configurations(shader, g, runs, progress);
  const std::vector<CullDiff> diffs = time_group(shader, g, mode, opt, progress, runs);
  std::vector<Result> rows;
  for (std::size_t i = 0; i < runs.culled.size(); ++i)
    rows.push_back(culled_row(g, mode, runs, i, diffs[i]));
  return rows;
}

Target target(std::string name, std::string description, std::optional<double> value,
              double threshold, std::string unit, std::string comparison, bool met_extra = true) {
  Target t{std::move(name),      std::move(description), value, threshold, std::move(unit), {},
           std::move(comparison)};
  if (value)
    t.met = met_extra && (t.comparison == ">=" ? *value >= threshold : *value <= threshold);
  return t;
}

// The target's group, one unranged group per light count on the table's image, and the
// target's lights on the table's image for comparison with the unranged rows.
std::vector<Group> make_groups(const Options& opt, const Image& target_image,
                               const Image& table_image, const std::vector<Light>& ranged,
                               const Reach& reach, const Reach& table_reach) {
  std::vector<Group> groups;
  {
    Group g;
    g.part = "target";
    g.light_set = "ranged";
    g.light_count = opt.target_lights;
    g.image = &target_image;
    g.scene = std::make_unique<Scene>(demo_scene(ranged));
    g.thresholds = {0.0};
    g.reached = reach.mean;
    g.shaded_only_baseline = true;
    groups.push_back(std::move(g));
  }
  for (unsigned count : opt.light_counts) {
    Group g;
    g.part = "table";
    g.light_set = "unranged";
    g.light_count = count;
    g.image = &table_image;
    g.scene = std::make_unique<Scene>(
        demo_scene(make_lights(count, kUnrangedTotalColour / static_cast<float>(count), 0.0f)));
    g.thresholds = kTableThresholds;
    groups.push_back(std::move(g));
  }
  {
    Group g;
    g.part = "table";
    g.light_set = "ranged";
    g.light_count = opt.target_lights;
    g.image = &table_image;
    g.scene = std::make_unique<Scene>(demo_scene(ranged));
    g.thresholds = {0.0};
    g.thresholds.insert(g.thresholds.end(), kTableThresholds.begin(), kTableThresholds.end());
    g.reached = table_reach.mean;
    groups.push_back(std::move(g));
  }
  return groups;
}

// The row of a group that failed, saying why.
Result failed_group_row(const Group& g, const Mode& mode, const std::exception& e) {
  Result r;
  r.kind = "clshade";
  r.precision = mode.name;
  r.name = "clshade " + mode.name + " " + g.part + " " + g.light_set + " " +
           std::to_string(g.light_count);
  r.error = e.what();
  CullFigures& f = r.cull.emplace();
  f.part = g.part;
  f.light_set = g.light_set;
  f.light_count = g.light_count;
  f.image = g.image->size();
  return r;
}

// Every group's rows in order; `failed` is set when a group failed.
std::vector<Result> run_groups(Context& context, const std::vector<Group>& groups, const Mode& mode,
                               const Options& opt, Progress& progress, bool& failed) {
  std::vector<Result> results;
  for (const Group& g : groups) {
    try {
      std::vector<Result> rows = run_group(context, g, mode, opt, progress);
      results.insert(results.end(), rows.begin(), rows.end());
    } catch (const std::exception& e) {
      failed = true;
      std::cerr << "clshade-bench: " << g.part << " " << g.light_set << " " << g.light_count << ": "
                << e.what() << "\n";
      results.push_back(failed_group_row(g, mode, e));
    }
  }
  return results;
}

std::vector<Target> culling_targets(const std::vector<Result>& results, const Options& opt,
                                    const Image& target_image, const Mode& mode) {
  std::vector<Target> targets;
  const Result* t0 = nullptr;
  double table_ratio = 0.0;
  bool table_measured = false, table_ok = true;
  for (const Result& r : results) {
    if (!r.error.empty() || !r.cull || !r.cull->diff) continue;
    if (r.cull->part == "target") t0 = &r;
    if (r.cull->part != "table" || !r.cull->diff->allowance_ratio) continue;
    table_measured = true;
    table_ratio = std::max(table_ratio, *r.cull->diff->allowance_ratio);
    table_ok = table_ok && r.cull->diff->over_allowance == 0 && r.cull->diff->nonfinite == 0;
  }
  const std::string target_what = std::to_string(opt.target_lights) + " ranged lights, " +
                                  target_image.size() + ", " + mode.name;
  targets.push_back(
      target("culling_target_speedup",
             "culled T = 0 >= 20x unculled, whole shade() calls (" + target_what + ")",
             t0 ? t0->cull->speedup : std::nullopt, 20.0, "x", ">="));
  const bool t0_ok = t0 && t0->cull->diff->over_allowance == 0 && t0->cull->diff->nonfinite == 0;
  targets.push_back(target(
      "culling_target_equal_within_precision_bound",
      "culled T = 0 equals unculled within the " + mode.name + " bound: max |diff| / bound <= 1",
      t0 ? t0->cull->diff->allowance_ratio : std::nullopt, 1.0, "", "<=", t0_ok));
  targets.push_back(target("culling_table_within_allowance",
                           "every table row within T + the " + mode.name +
                               " bound of unculled: max |diff| / (T + bound) <= 1",
                           table_measured ? std::optional<double>(table_ratio) : std::nullopt, 1.0,
                           "", "<=", table_ok));
  return targets;
}

// The header's descriptions of the scene, the lights, the rates and the errors.
void describe_culling_study(Json& h) {
  h["scene"] =
      "the demo G-buffer (render_demo_gbuffer) with scenes/default.json's materials, eye, "
      "ambient and specular model; its own lights replaced by generated ones";
  h["lights"] =
      "alternately point and spot lights from one seeded stream, uniform over x, z in [-8, 8] "
      "(the demo's ground square) and y in [0.25, 3]; attenuation (1, 0, 1); spots aimed down, "
      "tilted up to ~30 degrees, cutoff 30 to 60 degrees, integer exponent 2 to 16; colours random "
      "in "
      "[0.5, 1] per channel times a level: 0.4 for the ranged lights, 200 / count for the "
      "unranged sets (the same total at every count); no light ambient";
  h["rates"] =
      "sample_lights_per_s = shaded samples x every light of the scene / median "
      "ShadeStats::total_seconds (whole Shader::shade calls: tiling and light lists "
      "included); kernel_sample_lights_per_s the same over the median kernel time; "
      "speedup_vs_unculled the ratio of median total seconds; the unculled run of each light "
      "set is measured once, in the same rounds, and repeated in each of its rows; the "
      "target's unculled_shaded_only is the unculled call on the shaded samples alone "
      "(background removed before the call), speedup_vs_unculled_shaded_only against it";
  h["errors"] =
      "culled against unculled on the last run's rgb: max_abs_diff_vs_unculled over every "
      "channel (_rgb per channel); diff_allowance_ratio = max |culled - unculled| / "
      "(cull_threshold + the mode's bound at |unculled|, docs/NUMERICS.md, p the scene's "
      "largest exponent); no double reference (its cost grows with the light count)";
}

Json part_json(const Image& im, const std::string& description) {
  Json p;
  p["description"] = description;
  p["image"] = im.size();
  p["samples"] = im.g.samples.size();
  p["shaded_samples"] = im.shaded.size();
  return p;
}

Json target_part_json(const Options& opt, const Image& target_image, const Reach& reach) {
  Json target_part = part_json(
      target_image, std::to_string(opt.target_lights) +
                        " point and spot lights with ranges chosen for about " +
                        std::to_string(static_cast<int>(kCullingTargetReach)) +
                        " lights within range of a sample; culled at T = 0 against unculled");
  target_part["light_count"] = opt.target_lights;
  target_part["reached_lights_per_sample"] = reach.mean;
  target_part["reached_lights_min"] = reach.min;
  target_part["reached_lights_max"] = reach.max;
  target_part["reach_test_seconds"] = reach.seconds;
  target_part["cull_thresholds"] = Json::array({0.0});
  return target_part;
}

Json table_part_json(const Options& opt, const Image& table_image, const Reach& table_reach) {
  Json table_part = part_json(table_image,
                              "lights without ranges at each count against the thresholds, and "
                              "the target's ranged lights on the same image for comparison");
  table_part["light_counts"] = opt.light_counts;
  table_part["cull_thresholds"] = kTableThresholds;
  table_part["ranged_light_count"] = opt.target_lights;
  table_part["reached_lights_per_sample"] = table_reach.mean;
  table_part["reached_lights_min"] = table_reach.min;
  table_part["reached_lights_max"] = table_reach.max;
  return table_part;
}

}  // namespace

int run_culling(const Options& opt, const std::string& cmdline) {
  const auto t_start = std::chrono::steady_clock::now();
  const double load_start = load_average();
  Context context(opt.device);
  const DeviceInfo& dev = context.device();
  const Mode& mode = opt.modes.front();

  Progress progress(4 + (1 + static_cast<std::size_t>(opt.warmup + opt.repetitions) * 7) *
                            (2 + opt.light_counts.size()),
                    true);
  progress.step("demo G-buffers");
  const Image target_image = demo_image(opt.image_width, opt.image_height);
  const Image table_image = demo_image(opt.table_width, opt.table_height);

  // The target's ranges: solved for the reach, then the reach measured on every sample.
  progress.step("ranges for the target's reach");
  const float range_scale = range_scale_for_reach(
      make_lights(opt.target_lights, kRangedColour, 1.0f), target_image, kCullingTargetReach);
  const std::vector<Light> ranged = make_lights(opt.target_lights, kRangedColour, range_scale);
  progress.step("distance test on every sample");
  const Reach reach = measure_reach(ranged, target_image);
  const Reach table_reach = measure_reach(ranged, table_image);

  const std::vector<Group> groups =
      make_groups(opt, target_image, table_image, ranged, reach, table_reach);
  bool failed = false;
  const std::vector<Result> results = run_groups(context, groups, mode, opt, progress, failed);
  progress.finish();

  RunInfo info;
  info.targets = culling_targets(results, opt, target_image, mode);
  Json& h = info.header;
  h["tool"] = "clshade-bench";
  h["mode"] = "culling";
  h["device"] = device_json(dev);
  h["driver"] = dev.driver_version;
  h["cpu_model"] = cpu_model();
  h["cpu_threads"] = std::thread::hardware_concurrency();
  h["command_line"] = cmdline;
  h["repetitions"] = opt.repetitions;
  h["warmup"] = opt.warmup;
  h["modes"] = Json::array({mode.name});
  h["cull_tile_size"] = opt.cull_tile_size;
  describe_culling_study(h);
  h["precision_bound_exponent"] = largest_exponent(*groups.front().scene);
  h["range_scale"] = range_scale;
  h["range_factor"] = Json::array({kRangeFactorLow, kRangeFactorHigh});
  h["target"] = target_part_json(opt, target_image, reach);
  // The list build is measured after the runs, on the target's scene and image.
  h["list_build"] =
      measure_list_build(context, *groups.front().scene, target_image.view(),
                         static_cast<std::size_t>(opt.image_width), std::max(1, opt.repetitions));
  h["table"] = table_part_json(opt, table_image, table_reach);
  emit_run(std::cout, info, results, opt.json, opt.csv, seconds_since(t_start), load_start,
           print_culling_table);
  return failed ? 1 : 0;
}

}  // namespace clshade::bench
