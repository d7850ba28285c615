// Light culling (ShadeOptions::cull_threshold, Light::range) against the unculled path of the same
// mode and against the double reference, on seeded random scenes and on constructed boundary cases.
//
// Nothing here is expected from the culling code itself. Values are held to the unculled results
// and to shade_reference; the light lists (Outputs::lights) to counts the test derives from the
// scene alone: the lights whose range reaches a sample, the lights whose own contribution at a
// sample exceeds T (no list may leave those out), and, where the tile is known (a single tile),
// exactly the lights whose range reaches its bounding box.
#include <CL/cl_half.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

using test::SceneRecipe;

Context& context() { return test::context(); }

// One shader for the file: it holds nothing but its context, whose program cache every test then
// shares, so each kernel is built once.
Shader& shader() {
  static Shader s(context());
  return s;
}

constexpr double kThresholds[] = {0.0, 1.0 / 1024.0, 1.0 / 64.0};
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// What a run leaves in outputs it did not write.
constexpr float kUnwritten = -12345.0f;
constexpr std::uint32_t kUnwrittenCount = 0xdeadbeefu;

// Terms 0-3 are the float outputs; 4 is Outputs::rgb_double (reference precision only).
enum Term { kRgb = 0, kAmbient = 1, kDiffuse = 2, kSpecular = 3, kRgbDouble = 4 };
constexpr const char* kTermNames[] = {"rgb", "ambient", "diffuse", "specular", "rgb_double"};

struct Shaded {
  std::vector<float> out[4];
  std::vector<double> rgb_double;
  std::vector<std::uint32_t> lights;
  ShadeStats stats;
  int terms() const { return rgb_double.empty() ? 4 : 5; }
  double value(int t, std::size_t k) const {
    return t == kRgbDouble ? rgb_double[k] : static_cast<double>(out[t][k]);
  }
};

Outputs outputs_of(Shaded& r, std::size_t n, bool with_double) {
  for (auto& v : r.out) v.assign(3 * n, kUnwritten);
  r.lights.assign(n, kUnwrittenCount);
  Outputs out;
  out.rgb = r.out[kRgb];
  out.ambient = r.out[kAmbient];
  out.diffuse = r.out[kDiffuse];
  out.specular = r.out[kSpecular];
  out.lights = r.lights;
  if (with_double) {
    r.rgb_double.assign(3 * n, kUnwritten);
    out.rgb_double = r.rgb_double;
  }
  return out;
}

Shaded shade(const Scene& scene, const SampleBuffer& samples, const ShadeOptions& o) {
  Shaded r;
  const Outputs out = outputs_of(r, samples.size(), o.precision == Precision::Reference);
  r.stats = shader().shade(scene, samples.view(), out, o);
  return r;
}

using test::largest_exponent;

// The documented bound of each precision mode (docs/NUMERICS.md, "Precision modes and their
// bounds"; tests/shader_test.cpp and tests/extremes_test.cpp hold the unculled kernels to it), for
// a channel of value `v` whose term magnitude (test::term_magnitude) is `mag`:
//   reference: 1e-12 * mag + 16 * 2^-53 * p * |v|;
//   precise:   64 * 2^-23 * (1 + p) * |v| + 2^-24;
//   fast:      1/1024 where |v| <= 1, 1e-3 * |v| above, + 16 * 2^-24 * p * |v|.
// Ranges only multiply a light by a window in [0, 1], so term_magnitude, which leaves the window
// out, still bounds every term.
double mode_bound(Precision precision, double v, double mag, double p) {
  const double a = std::abs(v);
  switch (precision) {
    case Precision::Reference:
      return 1e-12 * mag + 16.0 * 0x1p-53 * p * a;
    case Precision::Precise:
      return 64.0 * 0x1p-23 * (1.0 + p) * a + 0x1p-24;
    case Precision::Fast:
      return (a <= 1.0 ? 1.0 / 1024.0 : 1e-3 * a) + 16.0 * 0x1p-24 * p * a;
  }
  return 0;
}

struct Tolerance {
  Precision precision = Precision::Precise;
  bool half = false;
  double p = 0;

  // Culled `c` against unculled `u`, both from the device in this mode. The library promises
  // |c - u| <= T + the mode's bound (include/clshade/shader.hpp); the bound is taken at the larger
  // of the two values. The per-light arithmetic is the same in both paths, so only the order of
  // the sums differs, far inside the bound. Where an output is rounded after the mode's
  // arithmetic (the float outputs of the reference precision, 2^-24 relative; half storage, 2^-11
  // relative and 2^-25 absolute in the subnormal range), each of the two results carries its own
  // rounding, so both are added.
  double between_runs(int term, double c, double u, double mag) const {
    double b = mode_bound(precision, std::max(std::abs(c), std::abs(u)), mag, p);
    if (precision == Precision::Reference && term != kRgbDouble)
      b += 0x1p-24 * (std::abs(c) + std::abs(u)) + 2 * 0x1p-149;
    if (half) b += 0x1p-11 * (std::abs(c) + std::abs(u)) + 2 * 0x1p-25;
    return b;
  }

  // A device value against the double reference `r` on the same inputs: the mode's bound at r
  // (plus the one rounding of the float outputs of the reference precision, or of half storage).
  double against_reference(int term, double r, double mag) const {
    double b = mode_bound(precision, r, mag, p);
    if (precision == Precision::Reference && term != kRgbDouble)
      b += 0x1p-24 * std::abs(r) + 0x1p-149;
    if (half) b += 0x1p-11 * std::abs(r) + 0x1p-25;
    return b;
  }
};

bool finite3(float a, float b, float c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

double distance(const Vec3& a, double x, double y, double z) {
  const double dx = a[0] - x, dy = a[1] - y, dz = a[2] - z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The library decides reach in float: a distance from float inputs evaluated in float is off by a
// few 2^-24 relative (below 1e-6). A light whose range ends within 1e-5 of the distance adds at
// most (1 - (1 - 1e-5)^4)^2 = 1.6e-9 of its unwindowed value there, so the counts below do not
// insist on it.
constexpr double kReachMargin = 1e-5;

// Blinn's half-vector h = (L + e) / |L + e| has no direction where L = -e (a light behind a
// sample seen from the back, n.e < 0 < n.L), and near there the float rounding of L and e, a few
// 2^-24, becomes an error of a few 2^-24 / |L + e| in n.h, which the power multiplies by p: the
// precise bound 64 * 2^-23 * (1 + p) holds down to |L + e| of about 1/64 (docs/NUMERICS.md).
// The comparisons with the reference leave out samples below this margin, with room for the
// constant, and count them; culled against unculled keeps them.
constexpr double kHalfVectorMargin = 0.04;

// Everything the checks need that depends only on the scene and the samples, computed once.
struct Prepared {
  const Scene* scene = nullptr;
  SampleBuffer samples;
  std::size_t image_width = 0;  // 0: Morton tiles
  unsigned tile_size = 0;       // 0: the library's default, 256
  std::vector<char> active;     // neither masked out nor non-finite: shaded
  std::size_t shaded = 0;
  std::vector<double> margin;     // test::discontinuity_margin, 1e300 where inactive
  std::vector<double> magnitude;  // test::term_magnitude
  // Per active sample: every light without a range, and every ranged light whose range reaches
  // the sample (distance below range * (1 - kReachMargin)).
  std::vector<std::uint32_t> in_reach;
  // Per T > 0 and active sample: the lights whose own contribution exceeds T (kept empty for
  // scenes with many lights, where computing it costs more than it adds).
  std::map<double, std::vector<std::uint32_t>> above;
  std::vector<double> ref[4];  // shade_reference: rgb, ambient, diffuse, specular; on demand
  std::size_t ambiguous = 0;   // active samples with margin below 1e-5
  // Blinn only (1e300 otherwise): the smallest |L + e| over the lights that light the sample
  // (n.L > 0, in reach), where the half-vector is ill-conditioned; see kHalfVectorMargin.
  std::vector<double> half_vector;
  std::size_t ill_conditioned = 0;  // active samples with half_vector below kHalfVectorMargin
};

std::vector<std::uint32_t> lights_in_reach(const Scene& scene, const SampleBuffer& s,
                                           const std::vector<char>& active, double margin) {
  std::vector<std::uint32_t> count(s.size(), 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!active[i]) continue;
    for (const Light& l : scene.lights()) {
      if (!has_range(l) || distance(l.position, s.px[i], s.py[i], s.pz[i]) < l.range * (1 - margin))
        ++count[i];
    }
  }
  return count;
}

// For T > 0: a light whose own contribution at a sample exceeds T in some channel (ambient +
// diffuse + specular, which is what it adds to the beauty) can be left out of no list that holds
// the sample, since its upper bound over the tile is at least that contribution. The contribution
// is the double reference of a scene holding that light alone, without global ambient or emission.
// The library's bound is computed in float: 1e-4 relative covers its rounding.
void count_lights_above(Prepared& p, const std::vector<double>& thresholds) {
  SceneDesc base = p.scene->desc();
  base.ambient = {0, 0, 0};
  base.clamp = false;
  for (Material& m : base.materials) m.emission = {0, 0, 0};
  for (double T : thresholds) p.above[T].assign(p.samples.size(), 0);
  const SampleBuffer& s = p.samples;
  for (const Light& l : p.scene->lights()) {
    SceneDesc d = base;
    d.lights = {l};
    const Scene one(d);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!p.active[i]) continue;
      const ReferenceSample r =
          shade_reference_sample(one, {s.px[i], s.py[i], s.pz[i]}, {s.nx[i], s.ny[i], s.nz[i]},
                                 s.material.empty() ? 0 : s.material[i]);
      double worst = 0;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, r.ambient[c] + r.diffuse[c] + r.specular[c]);
      for (double T : thresholds)
        if (worst > T * (1 + 1e-4)) ++p.above[T][i];
    }
  }
}

// The smallest |L + e| over the lights with n.L > 0 that reach sample i (kHalfVectorMargin).
double half_vector_margin(const Scene& scene, const SampleBuffer& s, std::size_t i) {
  const double v[3] = {s.px[i], s.py[i], s.pz[i]};
  double n[3] = {s.nx[i], s.ny[i], s.nz[i]}, e[3];
  for (int k = 0; k < 3; ++k) e[k] = scene.eye()[k] - v[k];
  auto normalise = [](double* a) {
    const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (len > 0)
      for (int k = 0; k < 3; ++k) a[k] /= len;
  };
  normalise(n);
  normalise(e);
  double margin = 1e300;
  for (const Light& l : scene.lights()) {
    double L[3];
    if (l.type == LightType::Directional) {
      for (int k = 0; k < 3; ++k) L[k] = -l.direction[k];
    } else {
      if (has_range(l) && distance(l.position, v[0], v[1], v[2]) >= l.range) continue;
      for (int k = 0; k < 3; ++k) L[k] = l.position[k] - v[k];
    }
    normalise(L);
    if (L[0] * n[0] + L[1] * n[1] + L[2] * n[2] <= 0) continue;
    double h2 = 0;
    for (int k = 0; k < 3; ++k) h2 += (L[k] + e[k]) * (L[k] + e[k]);
    margin = std::min(margin, std::sqrt(h2));
  }
  return margin;
}

// `above_thresholds`: the T > 0 for which to count the lights that no list may leave out.
std::unique_ptr<Prepared> prepare(const Scene& scene, SampleBuffer samples, std::size_t image_width,
                                  unsigned tile_size,
                                  const std::vector<double>& above_thresholds = {}) {
  auto p = std::make_unique<Prepared>();
  p->scene = &scene;
  p->samples = std::move(samples);
  p->image_width = image_width;
  p->tile_size = tile_size;
  const SampleBuffer& s = p->samples;
  const std::size_t n = s.size();
  p->active.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool masked = !s.mask.empty() && s.mask[i] == 0;
    p->active[i] =
        !masked && finite3(s.px[i], s.py[i], s.pz[i]) && finite3(s.nx[i], s.ny[i], s.nz[i]);
    p->shaded += p->active[i] ? 1 : 0;
  }
  p->margin.assign(n, 1e300);
  for (std::size_t i = 0; i < n; ++i) {
    if (!p->active[i]) continue;
    p->margin[i] = test::discontinuity_margin(scene, s, i);
    if (p->margin[i] < 1e-5) ++p->ambiguous;
  }
  p->half_vector.assign(n, 1e300);
  if (scene.specular_model() == SpecularModel::Blinn) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!p->active[i]) continue;
      p->half_vector[i] = half_vector_margin(scene, s, i);
      if (p->half_vector[i] < kHalfVectorMargin) ++p->ill_conditioned;
    }
  }
  p->magnitude = test::term_magnitude(scene, s);
  p->in_reach = lights_in_reach(scene, s, p->active, kReachMargin);
  if (!above_thresholds.empty()) count_lights_above(*p, above_thresholds);
  return p;
}

const std::vector<double>* reference_of(Prepared& p) {
  if (p.ref[0].empty()) {
    const std::size_t n = p.samples.size();
    for (auto& v : p.ref) v.assign(3 * n, 0.0);
    shade_reference(*p.scene, p.samples.view(), p.ref[0].data(), p.ref[1].data(), p.ref[2].data(),
                    p.ref[3].data());
  }
  return p.ref;
}

// Holds every channel of every term of `got` to `want(term, k)` within `tol(term, k, got, want)`,
// skipping samples within 1e-5 (in cosine units) of a discontinuity of the model, where float and
// double, or two float evaluations, may fall on different sides (tests/shader_test.cpp does the
// same; prepare() counts those samples and the callers bound their number). Returns the largest
// |got - want| seen.
// With `reference`, also samples where Blinn's half-vector is ill-conditioned (kHalfVectorMargin).
template <typename Want, typename Tol>
double expect_close(const Prepared& p, const Shaded& got, Want want, Tol tol,
                    const std::string& what, bool reference = false) {
  std::size_t failures = 0;
  double worst = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    if (!p.active[i] || p.margin[i] < 1e-5) continue;
    if (reference && p.half_vector[i] < kHalfVectorMargin) continue;
    for (int t = 0; t < got.terms(); ++t) {
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * i + c;
        const double g = got.value(t, k);
        const double w = want(t, k);
        const double err = std::abs(g - w);
        const double bound = tol(t, k, g, w);
        worst = std::max(worst, err);
        if (!(err <= bound) && failures++ < 8) {
          ADD_FAILURE() << what << ": " << kTermNames[t] << " of sample " << i << " channel " << c
                        << ": got " << g << ", want " << w << ", |diff| " << err << " > " << bound;
        }
      }
    }
  }
  EXPECT_EQ(failures, 0u) << what;
  return worst;
}

// Inactive samples (masked out, or non-finite under ShadeAsZero) get exactly 0 everywhere and
// evaluate no light; every output is written.
void expect_inactive_zero_and_all_written(const Prepared& p, const Shaded& r,
                                          const std::string& what) {
  std::size_t failures = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    if (r.lights[i] == kUnwrittenCount && failures++ < 8)
      ADD_FAILURE() << what << ": lights of sample " << i << " not written";
    for (int t = 0; t < r.terms(); ++t)
      for (int c = 0; c < 3; ++c) {
        const double v = r.value(t, 3 * i + c);
        if (v == kUnwritten && failures++ < 8)
          ADD_FAILURE() << what << ": " << kTermNames[t] << " of sample " << i << " not written";
        if (!p.active[i] && v != 0.0 && failures++ < 8)
          ADD_FAILURE() << what << ": " << kTermNames[t] << " of inactive sample " << i << " is "
                        << v << ", not 0";
      }
    if (!p.active[i] && r.lights[i] != 0 && failures++ < 8)
      ADD_FAILURE() << what << ": inactive sample " << i << " evaluated " << r.lights[i]
                    << " lights";
  }
  EXPECT_EQ(failures, 0u) << what;
}

// Outputs::lights averaged over the shaded samples is ShadeStats::mean_lights (summed in double;
// 1e-12 relative covers the order of the sum).
void expect_mean_matches(const Prepared& p, const Shaded& r, const std::string& what) {
  double sum = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i)
    if (p.active[i]) sum += r.lights[i];
  const double mean = p.shaded ? sum / static_cast<double>(p.shaded) : 0.0;
  EXPECT_NEAR(r.stats.mean_lights, mean, 1e-12 * std::max(1.0, mean)) << what;
}

ShadeOptions options_for(const Prepared& p, Precision precision, KernelShape shape) {
  ShadeOptions o;
  o.precision = precision;
  o.shape = shape;
  o.cull_tile_size = p.tile_size;
  o.image_width = p.image_width;
  return o;
}

std::string describe(const Prepared& p, const ShadeOptions& o) {
  return std::string(to_string(o.precision)) + " " + to_string(o.shape) +
         (o.half_storage ? " half" : "") + (o.specialise == Specialise::Never ? " generic" : "") +
         ", " + std::to_string(p.scene->lights().size()) + " lights, " +
         std::to_string(p.samples.size()) + " samples, " +
         (p.image_width ? "image tiles (width " + std::to_string(p.image_width) + ")"
                        : std::string("Morton tiles")) +
         ", tile size " + std::to_string(p.tile_size) +
         ", T = " + std::to_string(o.cull_threshold) +
         (o.cull_normal_cone ? "" : ", no normal cone");
}

// The unculled run: every shaded sample evaluates every light, and no culling is reported.
void check_unculled(const Prepared& p, const Shaded& u, const std::string& what) {
  expect_inactive_zero_and_all_written(p, u, what);
  const std::uint32_t all = static_cast<std::uint32_t>(p.scene->lights().size());
  std::size_t failures = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i)
    if (p.active[i] && u.lights[i] != all && failures++ < 5)
      ADD_FAILURE() << what << ": sample " << i << " evaluated " << u.lights[i] << " of " << all;
  EXPECT_EQ(failures, 0u) << what;
  EXPECT_EQ(u.stats.tiles, 0u) << what;
  EXPECT_EQ(u.stats.cull_bound, 0.0) << what;
  EXPECT_EQ(u.stats.mean_lights, p.shaded ? static_cast<double>(all) : 0.0) << what;
}

// One culled run at threshold T against the unculled run of the same options (and, when `ref`,
// against the reference), with its light counts against what the scene implies. `at_zero` is the
// T = 0 run of the same tiling, for T > 0 (null otherwise).
void check_culled(const Prepared& p, const ShadeOptions& o, const Shaded& c, const Shaded& u,
                  const Shaded* at_zero, const std::vector<double>* ref) {
  const double T = o.cull_threshold;
  const std::string what = describe(p, o);
  const Tolerance tol{o.precision, o.half_storage, largest_exponent(*p.scene)};
  expect_inactive_zero_and_all_written(p, c, what);

  EXPECT_GE(c.stats.cull_bound, 0.0) << what;
  EXPECT_LE(c.stats.cull_bound, T) << what;
  // Lights beyond their range add exactly 0, so T = 0 leaves out nothing with a bound above 0.
  if (T == 0) EXPECT_EQ(c.stats.cull_bound, 0.0) << what;
  // A tile holds at most cull_tile_size samples. Where no list could leave a light out (no
  // positional light, or T = 0 and no range) the library may shade without tiles (tiles 0).
  const std::size_t ts = p.tile_size ? p.tile_size : 256;
  bool positional = false, ranged = false;
  for (const Light& l : p.scene->lights()) {
    positional = positional || l.type != LightType::Directional;
    ranged = ranged || has_range(l);
  }
  if (c.stats.tiles != 0 || (positional && (T > 0 || ranged)))
    EXPECT_GE(c.stats.tiles, (p.shaded + ts - 1) / ts) << what;
  expect_mean_matches(p, c, what);

  const double bound = c.stats.cull_bound;
  expect_close(
      p, c, [&](int t, std::size_t k) { return u.value(t, k); },
      [&](int t, std::size_t k, double g, double w) {
        return T + tol.between_runs(t, g, w, p.magnitude[k]);
      },
      what + ", culled against unculled within T + the mode's bound");
  expect_close(
      p, c, [&](int t, std::size_t k) { return u.value(t, k); },
      [&](int t, std::size_t k, double g, double w) {
        return bound + tol.between_runs(t, g, w, p.magnitude[k]);
      },
      what + ", culled against unculled within stats.cull_bound + the mode's bound");
  if (ref) {
    expect_close(
        p, c, [&](int t, std::size_t k) { return ref[t == kRgbDouble ? kRgb : t][k]; },
        [&](int t, std::size_t k, double, double w) {
          return T + tol.against_reference(t, w, p.magnitude[k]);
        },
        what + ", culled against the reference within T + the mode's bound", true);
  }

  const std::uint32_t all = static_cast<std::uint32_t>(p.scene->lights().size());
  const std::vector<std::uint32_t>* above = nullptr;
  if (T > 0 && p.above.count(T)) above = &p.above.at(T);
  std::size_t failures = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    if (!p.active[i]) continue;
    const std::uint32_t got = c.lights[i];
    auto fail = [&](const std::string& why) {
      if (failures++ < 8)
        ADD_FAILURE() << what << ": sample " << i << " (" << p.samples.px[i] << ", "
                      << p.samples.py[i] << ", " << p.samples.pz[i] << ") evaluated " << got
                      << " lights; " << why;
    };
    if (got > all) fail("more than the scene's " + std::to_string(all));
    // T = 0 leaves out only lights beyond their range, never one that reaches the sample.
    if (T == 0 && got < p.in_reach[i])
      fail(std::to_string(p.in_reach[i]) + " lights reach it (no range, or within range)");
    // T > 0 leaves out what T = 0 leaves out, and more.
    if (at_zero && got > at_zero->lights[i])
      fail("T = 0 evaluated only " + std::to_string(at_zero->lights[i]));
    if (above && got < (*above)[i])
      fail(std::to_string((*above)[i]) + " lights each add more than T there");
  }
  EXPECT_EQ(failures, 0u) << what;
}

// The unculled run and a culled run at each threshold, each checked as above; returns the culled
// runs in the order of `thresholds` (the unculled one last).
std::vector<Shaded> check_thresholds(Prepared& p, ShadeOptions o,
                                     const std::vector<double>& thresholds,
                                     bool against_reference) {
  const std::vector<double>* ref = against_reference ? reference_of(p) : nullptr;
  const Tolerance tol{o.precision, o.half_storage, largest_exponent(*p.scene)};
  // What the comparisons leave out must stay a small part of the samples to be a fair test.
  EXPECT_LE(p.ambiguous, p.shaded / 10 + 2) << "too many samples near a discontinuity";
  if (ref)
    EXPECT_LE(p.ill_conditioned, p.shaded / 10 + 2)
        << "too many samples left out of the comparisons with the reference";
  o.cull_threshold = -1.0;
  Shaded u = shade(*p.scene, p.samples, o);
  const std::string what = describe(p, o);
  check_unculled(p, u, what);
  if (ref) {
    expect_close(
        p, u, [&](int t, std::size_t k) { return ref[t == kRgbDouble ? kRgb : t][k]; },
        [&](int t, std::size_t k, double, double w) {
          return tol.against_reference(t, w, p.magnitude[k]);
        },
        what + ", unculled against the reference", true);
  }
  std::vector<Shaded> runs;
  runs.reserve(thresholds.size() + 1);  // at_zero points into it
  const Shaded* at_zero = nullptr;
  for (double T : thresholds) {
    o.cull_threshold = T;
    runs.push_back(shade(*p.scene, p.samples, o));
    check_culled(p, o, runs.back(), u, T > 0 ? at_zero : nullptr, ref);
    if (T == 0) at_zero = &runs.back();
  }
  runs.push_back(std::move(u));
  return runs;
}

// ---------------------------------------------------------------------------------------------
// Seeded random scenes

float uniform(std::mt19937& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}

// Distance from p to the cube [-1, 1]^3, where the samples lie.
double distance_to_cube(const Vec3& p) {
  double s = 0;
  for (float v : p) {
    const double out = std::max(0.0, std::abs(static_cast<double>(v)) - 1.0);
    s += out * out;
  }
  return std::sqrt(s);
}

// test::random_scene with `lights` lights, then every other light dimmed to 1e-5 to 1e-2 of its
// drawn colour (so that T > 0 has lights it may leave out) and, with `ranges`, seven in eight
// point and spot lights given a range that reaches 0.25 to 1.5 into the sample cube (so each
// reaches part of the samples; the eighth keeps no range).
Scene random_culling_scene(unsigned seed, int lights, bool ranges, SpecularModel model,
                           bool clamp = false) {
  std::mt19937 rng(seed);
  SceneRecipe r;
  if (lights == 1) {
    r.directional = 0, r.point = 0, r.spot = 1;
  } else {
    r.directional = std::max(1, lights / 64);
    r.point = (lights - r.directional) / 2;
    r.spot = lights - r.directional - r.point;
  }
  r.model = model;
  r.clamp = clamp;
  r.materials = 5;
  SceneDesc d = test::random_scene(rng, r).desc();
  for (std::size_t j = 0; j < d.lights.size(); ++j) {
    Light& l = d.lights[j];
    if (j % 2 == 1) {
      const float dim = std::pow(10.0f, uniform(rng, -5.0f, -2.0f));
      for (int c = 0; c < 3; ++c) {
        l.color[c] *= dim;
        l.ambient[c] *= dim;
      }
    }
    if (ranges && l.type != LightType::Directional && j % 8 != 7)
      l.range = static_cast<float>(distance_to_cube(l.position) + uniform(rng, 0.25f, 1.5f));
  }
  return Scene(d);
}

// A W x H image of samples (row-major, as a G-buffer): positions on a gentle height field over
// [-1, 1]^2, so that screen tiles are compact in space; normals and materials as
// test::random_samples draws them.
SampleBuffer image_samples(std::mt19937& rng, std::size_t w, std::size_t h, int materials) {
  SampleBuffer s = test::random_samples(rng, w * h, materials);
  for (std::size_t y = 0; y < h; ++y)
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      s.px[i] = -1.0f + 2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(w);
      s.py[i] = -1.0f + 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(h);
      s.pz[i] =
          0.25f * std::sin(3.0f * s.px[i]) * std::cos(2.0f * s.py[i]) + uniform(rng, -0.05f, 0.05f);
    }
  return s;
}

// Turns every normal towards the eye, as the visible samples of a G-buffer are. Then wherever a
// light is in front (n.L > 0), |L + e| >= n.L + n.e > n.e, so Blinn's half-vector is
// ill-conditioned (kHalfVectorMargin) only at grazing views, and rarely.
SampleBuffer facing_the_eye(const Scene& scene, SampleBuffer s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double dot = (scene.eye()[0] - s.px[i]) * s.nx[i] + (scene.eye()[1] - s.py[i]) * s.ny[i] +
                       (scene.eye()[2] - s.pz[i]) * s.nz[i];
    if (dot < 0) {
      s.nx[i] = -s.nx[i];
      s.ny[i] = -s.ny[i];
      s.nz[i] = -s.nz[i];
    }
  }
  return s;
}

struct SweepCase {
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Prepared> sets[2];  // a random cloud (Morton tiles) and an image (image tiles)
};

// Light counts 1, 7, 64, 512, 4096, each with and without ranges, built once for the file. The
// specular model alternates so that each count sees both with one of the range settings, and both
// models see ranges. Samples and tile sizes are kept small enough for the file to stay fast:
// 2048 samples (1024 with 512 lights, 256 with 4096), tiles of 16 to 256 samples so that every
// scene has 8 to 128 tiles.
SweepCase& sweep_case(int lights, bool ranges) {
  static std::map<std::pair<int, bool>, SweepCase> cases;
  SweepCase& sc = cases[{lights, ranges}];
  if (sc.scene) return sc;
  const int index = lights == 1 ? 0 : lights == 7 ? 1 : lights == 64 ? 2 : lights == 512 ? 3 : 4;
  const unsigned tile_size[] = {16, 32, 256, 64, 16};
  const unsigned seed = 100 + 10 * index + (ranges ? 1 : 0);
  const SpecularModel model = (index + ranges) % 2 ? SpecularModel::Blinn : SpecularModel::Phong;
  sc.scene = std::make_unique<Scene>(
      random_culling_scene(seed, lights, ranges, model, /*clamp=*/lights == 7 && !ranges));
  std::mt19937 rng(seed + 1000);
  const std::size_t n = lights == 4096 ? 256 : lights == 512 ? 1024 : 2048;
  // Counting lights above T needs the reference of each light alone: only for the smaller scenes.
  const std::vector<double> above =
      lights <= 64 ? std::vector<double>{kThresholds[1], kThresholds[2]} : std::vector<double>{};
  sc.sets[0] = prepare(*sc.scene, facing_the_eye(*sc.scene, test::random_samples(rng, n, 5)), 0,
                       tile_size[index], above);
  const std::size_t width = n == 2048 ? 64 : n == 1024 ? 32 : 16;
  sc.sets[1] =
      prepare(*sc.scene, facing_the_eye(*sc.scene, image_samples(rng, width, n / width, 5)), width,
              tile_size[index], above);
  return sc;
}

struct Mode {
  Precision precision;
  KernelShape shape;
};

std::string mode_name(const testing::TestParamInfo<Mode>& info) {
  return std::string(to_string(info.param.precision)) + "_" + to_string(info.param.shape);
}

const std::vector<double> kAllThresholds(std::begin(kThresholds), std::end(kThresholds));

class CullAgainstUnculled : public testing::TestWithParam<Mode> {
 protected:
  Precision precision() const { return GetParam().precision; }
  ShadeOptions options(const Prepared& p) const {
    return options_for(p, GetParam().precision, GetParam().shape);
  }

  // Each threshold in each tiling; T = 1/64 once more without the normal cone; precise also
  // against the reference. The generic kernel: it is built once per mode, where the specialised
  // one would be built again for every scene (SpecialisedKernel covers that).
  void sweep(int lights, bool ranges) {
    SweepCase& sc = sweep_case(lights, ranges);
    for (auto& set : sc.sets) {
      Prepared& p = *set;
      ShadeOptions o = options(p);
      o.specialise = Specialise::Never;
      const bool against_reference = precision() == Precision::Precise;
      const std::vector<Shaded> runs = check_thresholds(p, o, kAllThresholds, against_reference);
      // Half the lights are dimmed to 1e-5..1e-2: with 64 lights or more, dozens of bounds far
      // below 1/64 fit in every tile's budget, so T = 1/64 evaluates fewer lights than T = 0.
      if (lights >= 64)
        EXPECT_LT(runs[2].stats.mean_lights, runs[0].stats.mean_lights)
            << describe(p, o) << ": T = 1/64 against T = 0";
      // The normal cone changes nothing unculled or at T = 0: those runs serve again.
      o.cull_normal_cone = false;
      o.cull_threshold = 1.0 / 64.0;
      check_culled(p, o, shade(*p.scene, p.samples, o), runs.back(), &runs[0], nullptr);
    }
  }
};

TEST_P(CullAgainstUnculled, OneSpotLight) { sweep(1, false); }
TEST_P(CullAgainstUnculled, OneSpotLightWithRange) { sweep(1, true); }
TEST_P(CullAgainstUnculled, SevenLights) { sweep(7, false); }
TEST_P(CullAgainstUnculled, SevenLightsWithRanges) { sweep(7, true); }
TEST_P(CullAgainstUnculled, Lights64) { sweep(64, false); }
TEST_P(CullAgainstUnculled, Lights64WithRanges) { sweep(64, true); }
TEST_P(CullAgainstUnculled, Lights512) { sweep(512, false); }
TEST_P(CullAgainstUnculled, Lights512WithRanges) { sweep(512, true); }
TEST_P(CullAgainstUnculled, Lights4096) { sweep(4096, false); }
TEST_P(CullAgainstUnculled, Lights4096WithRanges) { sweep(4096, true); }

// The scene-specialised kernel (the default), whose light groups a tile's list must respect.
TEST_P(CullAgainstUnculled, SpecialisedKernel) {
  SweepCase& sc = sweep_case(64, true);
  for (auto& set : sc.sets)
    check_thresholds(*set, options(*set), kAllThresholds, precision() == Precision::Precise);
}

// Without ranges T = 0 is the unculled path, bit for bit (include/clshade/shader.hpp), in the
// specialised and the generic kernel alike.
TEST_P(CullAgainstUnculled, ZeroThresholdWithoutRangesIsBitIdentical) {
  for (int lights : {7, 64}) {
    for (bool specialise : {false, true}) {
      // The specialised kernel is built anew for each scene and mode: once, in one mode.
      if (specialise && (lights == 7 || precision() != Precision::Precise)) continue;
      for (auto& set : sweep_case(lights, false).sets) {
        ShadeOptions o = options(*set);
        o.specialise = specialise ? Specialise::Always : Specialise::Never;
        const Shaded u = shade(*set->scene, set->samples, o);
        o.cull_threshold = 0.0;
        const Shaded c = shade(*set->scene, set->samples, o);
        const std::string what = describe(*set, o);
        for (int t = 0; t < 4; ++t)
          EXPECT_EQ(std::memcmp(c.out[t].data(), u.out[t].data(), c.out[t].size() * sizeof(float)),
                    0)
              << kTermNames[t] << " differs, " << what;
        if (!u.rgb_double.empty())
          EXPECT_EQ(std::memcmp(c.rgb_double.data(), u.rgb_double.data(),
                                c.rgb_double.size() * sizeof(double)),
                    0)
              << "rgb_double differs, " << what;
        EXPECT_EQ(c.lights, u.lights) << what;
        EXPECT_EQ(c.stats.mean_lights, static_cast<double>(lights)) << what;
        EXPECT_EQ(c.stats.cull_bound, 0.0) << what;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllModes, CullAgainstUnculled,
                         testing::Values(Mode{Precision::Reference, KernelShape::Vector},
                                         Mode{Precision::Reference, KernelShape::Scalar},
                                         Mode{Precision::Precise, KernelShape::Vector},
                                         Mode{Precision::Precise, KernelShape::Scalar},
                                         Mode{Precision::Fast, KernelShape::Vector},
                                         Mode{Precision::Fast, KernelShape::Scalar}),
                         mode_name);

// ---------------------------------------------------------------------------------------------
// Constructed cases, in every mode and shape (the generic kernel, as in the sweep)

Light directional(Vec3 direction, Vec3 colour = {1, 1, 1}) {
  Light l;
  l.type = LightType::Directional;
  l.direction = direction;
  l.color = colour;
  return l;
}

Light point(Vec3 position, float range, Vec3 colour = {1, 1, 1}, Vec3 attenuation = {1, 0, 0},
            Vec3 ambient = {0, 0, 0}) {
  Light l;
  l.type = LightType::Point;
  l.position = position;
  l.range = range;
  l.color = colour;
  l.attenuation = attenuation;
  l.ambient = ambient;
  return l;
}

Light spot(Vec3 position, Vec3 direction, float cutoff, float exponent, float range,
           Vec3 colour = {1, 1, 1}, Vec3 ambient = {0, 0, 0}) {
  Light l = point(position, range, colour, {1, 0, 0}, ambient);
  l.type = LightType::Spot;
  l.direction = direction;
  l.cutoff = cutoff;
  l.exponent = exponent;
  return l;
}

std::vector<Material> some_materials() {
  std::vector<Material> ms;
  for (int i = 0; i < 3; ++i) {
    Material m;
    m.name = "m" + std::to_string(i);
    m.ambient = {0.2f, 0.1f + 0.1f * i, 0.3f};
    m.diffuse = {0.8f, 0.5f, 0.3f + 0.2f * i};
    m.specular = {0.5f, 0.5f * i, 0.4f};
    m.emission = i == 2 ? Vec3{0.05f, 0.1f, 0.0f} : Vec3{0, 0, 0};
    m.shininess = 4.0f + 12.0f * i;
    ms.push_back(m);
  }
  return ms;
}

Scene scene_of(std::vector<Light> lights, SpecularModel model = SpecularModel::Phong,
               Vec3 eye = {0.5f, -1.0f, 4.0f}) {
  SceneDesc d;
  d.eye = eye;
  d.ambient = {0.05f, 0.04f, 0.03f};
  d.specular_model = model;
  d.materials = some_materials();
  d.lights = std::move(lights);
  return Scene(d);
}

// A plane z = 0 of w x h samples 1/16 apart, centred on the origin (every coordinate exact in
// float), with normals near `normal` (jittered by `jitter`) and materials 0 to 2.
SampleBuffer plane_samples(std::mt19937& rng, std::size_t w, std::size_t h, Vec3 normal,
                           float jitter) {
  SampleBuffer s;
  s.resize(w * h);
  s.material.resize(w * h);
  for (std::size_t y = 0; y < h; ++y)
    for (std::size_t x = 0; x < w; ++x) {
      const std::size_t i = y * w + x;
      s.px[i] = (static_cast<float>(x) - static_cast<float>(w / 2)) / 16.0f;
      s.py[i] = (static_cast<float>(y) - static_cast<float>(h / 2)) / 16.0f;
      s.pz[i] = 0.0f;
      s.nx[i] = normal[0] + uniform(rng, -jitter, jitter);
      s.ny[i] = normal[1] + uniform(rng, -jitter, jitter);
      s.nz[i] = normal[2] + uniform(rng, -jitter, jitter);
      s.material[i] = static_cast<std::uint32_t>(i % 3);
    }
  return s;
}

// The number of lights whose range reaches the box [lo, hi] (strictly: distance below the range),
// plus every light without a range: the exact list of a tile with that bounding box at T = 0.
std::uint32_t lights_reaching_box(const Scene& scene, const Vec3& lo, const Vec3& hi) {
  std::uint32_t n = 0;
  for (const Light& l : scene.lights()) {
    if (!has_range(l)) {
      ++n;
      continue;
    }
    double s = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = std::max({0.0, static_cast<double>(lo[c]) - l.position[c],
                                 static_cast<double>(l.position[c]) - hi[c]});
      s += d * d;
    }
    if (std::sqrt(s) < l.range) ++n;
  }
  return n;
}

void bounding_box(const SampleBuffer& s, Vec3& lo, Vec3& hi) {
  lo = {s.px[0], s.py[0], s.pz[0]};
  hi = lo;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float v[3] = {s.px[i], s.py[i], s.pz[i]};
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], v[c]);
      hi[c] = std::max(hi[c], v[c]);
    }
  }
}

void expect_every_count(const Prepared& p, const Shaded& r, std::uint32_t want,
                        const std::string& what) {
  std::size_t failures = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i)
    if (p.active[i] && r.lights[i] != want && failures++ < 5)
      ADD_FAILURE() << what << ": sample " << i << " evaluated " << r.lights[i] << " lights, not "
                    << want;
  EXPECT_EQ(failures, 0u) << what;
}

class CullEdges : public testing::TestWithParam<Mode> {
 protected:
  ShadeOptions options(const Prepared& p) const {
    ShadeOptions o = options_for(p, GetParam().precision, GetParam().shape);
    o.specialise = Specialise::Never;
    return o;
  }
  std::vector<Shaded> check(Prepared& p, const std::vector<double>& thresholds = kAllThresholds) {
    return check_thresholds(p, options(p), thresholds, true);
  }
};

// Small ranges around lights inside the sample cube: T = 0 evaluates far fewer lights than the
// scene has, yet every light that reaches a sample. Each range is at most 0.3 and a tile of 64 of
// the 2048 samples spans about 0.6 of the cube's 2, so a light reaches about a quarter of the
// tiles: the mean is held below half the count.
TEST_P(CullEdges, SmallRangesEvaluateFewerLightsButEveryLightInReach) {
  std::mt19937 rng(300);
  std::vector<Light> lights = {directional({0.2f, -0.3f, -1.0f})};
  for (int j = 0; j < 64; ++j) {
    const Vec3 at{uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
    const float range = uniform(rng, 0.1f, 0.3f);
    if (j % 3 == 2)
      lights.push_back(spot(at, {uniform(rng, -1, 1), uniform(rng, -1, 1), -1.0f}, 60.0f, 2.0f,
                            range, {3, 3, 3}, {0.1f, 0.1f, 0.1f}));
    else
      lights.push_back(point(at, range, {2, 1, 1}, {0.5f, 0.5f, 0.5f}));
  }
  const Scene scene = scene_of(lights, SpecularModel::Blinn);
  const std::size_t all = scene.lights().size();
  for (bool image : {false, true}) {
    SampleBuffer s = image ? image_samples(rng, 64, 32, 3) : test::random_samples(rng, 2048, 3);
    auto p = prepare(scene, facing_the_eye(scene, std::move(s)), image ? 64 : 0, 64,
                     {kThresholds[1], kThresholds[2]});
    const std::vector<Shaded> runs = check(*p);
    const Shaded& t0 = runs[0];
    const std::string what = describe(*p, options(*p));
    EXPECT_LT(t0.stats.mean_lights, all / 2.0) << what;
    EXPECT_LT(*std::max_element(t0.lights.begin(), t0.lights.end()), all) << what;
  }
}

// One Morton tile (16 samples, tile size 16): its bounding box is the samples' own, so the list at
// T = 0 is known exactly: every light without a range, and every light whose range reaches the
// box; lights on its faces and corner are in it (distance 0).
TEST_P(CullEdges, LightsOnTheFacesOfASingleTilesBoundingBox) {
  std::mt19937 rng(301);
  SampleBuffer s = test::random_samples(rng, 16, 3);
  Vec3 lo, hi;
  bounding_box(s, lo, hi);
  const float ymid = 0.5f * (lo[1] + hi[1]), zmid = 0.5f * (lo[2] + hi[2]);
  const float xout = hi[0] + 0.5f;
  const double gap = static_cast<double>(xout) - hi[0];
  std::vector<Light> lights = {
      directional({0.3f, 0.2f, -1.0f}),
      point({hi[0], ymid, zmid}, 0.2f, {2, 2, 1}, {1, 0, 0}, {0.3f, 0.3f, 0.3f}),  // on a face
      point(hi, 0.1f, {3, 1, 1}, {0, 0, 1}),                                       // a corner
      point({xout, ymid, zmid}, static_cast<float>(gap * 1.001), {4, 4, 4}, {1, 0, 0},
            {0.2f, 0.2f, 0.2f}),  // just reaching the face
      point({xout, ymid, zmid}, static_cast<float>(gap * 0.999), {4, 4, 4}),  // just short of it
      // On the face y = lo and pointing away: its cone misses every sample, but T = 0 looks at
      // ranges only.
      spot({0.5f * (lo[0] + hi[0]), lo[1], zmid}, {0, -1, 0}, 30.0f, 1.0f, 1.0f, {5, 5, 5}),
      point({hi[0] + 3.0f, ymid, zmid}, 1.0f, {9, 9, 9}),         // far beyond its range
      point({0.0f, 0.0f, 4.0f}, 0.0f, {1, 1, 1}, {0, 0, 0.25f}),  // no range
  };
  const Scene scene = scene_of(lights);
  const std::uint32_t want = lights_reaching_box(scene, lo, hi);
  ASSERT_EQ(want, 6u) << "the construction itself";
  auto p = prepare(scene, s, 0, 16, {kThresholds[1], kThresholds[2]});
  const std::vector<Shaded> runs = check(*p);
  EXPECT_EQ(runs[0].stats.tiles, 1u);
  expect_every_count(*p, runs[0], want, describe(*p, options(*p)) + ", T = 0");
  // The same samples as a 4 x 4 image, whatever shape its screen tiles take.
  auto q = prepare(scene, s, 4, 16, {kThresholds[1], kThresholds[2]});
  check(*q);
}

// Samples on the plane z = 0 with lights in that plane, on the grid's lines, and with small
// ranges: every tile's bounding box is flat, so each light lies on a face of the boxes it touches.
TEST_P(CullEdges, LightsInThePlaneOfFlatTiles) {
  std::mt19937 rng(302);
  std::vector<Light> lights = {directional({0.1f, 0.4f, -1.0f}, {0.5f, 0.5f, 0.5f})};
  for (int j = 0; j < 24; ++j) {
    const float x = static_cast<float>(static_cast<int>(rng() % 32) - 16) / 16.0f;
    const float y = (static_cast<float>(static_cast<int>(rng() % 32) - 16) + 0.5f) / 16.0f;
    lights.push_back(point({x, y, 0.0f}, uniform(rng, 0.1f, 0.25f), {1, 2, 1}, {1, 0.5f, 0},
                           {0.2f, 0.2f, 0.2f}));
  }
  const Scene scene = scene_of(lights);
  const SampleBuffer s = plane_samples(rng, 32, 32, {0.3f, 0.2f, 1.0f}, 0.1f);
  for (unsigned tile : {16u, 64u})
    for (std::size_t width : {std::size_t{0}, std::size_t{32}}) {
      auto p = prepare(scene, s, width, tile, {kThresholds[1], kThresholds[2]});
      check(*p);
    }
}

// A range of 1e30 is a window of exactly 1 at these distances: the same lights, and the values of
// the scene without ranges within the mode's bound.
TEST_P(CullEdges, HugeRangeBehavesAsNoRange) {
  SweepCase& sc = sweep_case(64, false);
  SceneDesc d = sc.scene->desc();
  for (Light& l : d.lights)
    if (l.type != LightType::Directional) l.range = 1e30f;
  const Scene huge(d);
  for (auto& set : sc.sets) {
    auto p = prepare(huge, set->samples, set->image_width, set->tile_size);
    const std::vector<Shaded> runs = check(*p, {0.0, 1.0 / 64.0});
    ShadeOptions o = options(*set);
    const Shaded plain = shade(*sc.scene, set->samples, o);
    o.cull_threshold = 1.0 / 64.0;
    const Shaded plain_culled = shade(*sc.scene, set->samples, o);
    const std::string what = describe(*p, options(*p));
    expect_every_count(*p, runs[0], 64, what + ", T = 0");
    EXPECT_EQ(runs[1].lights, plain_culled.lights) << what << ", T = 1/64";
    const Tolerance tol{o.precision, false, largest_exponent(huge)};
    for (const Shaded* r : {&runs[0], &runs[2]})
      expect_close(
          *p, *r, [&](int t, std::size_t k) { return plain.value(t, k); },
          [&](int t, std::size_t k, double g, double w) {
            return tol.between_runs(t, g, w, p->magnitude[k]);
          },
          what + ", range 1e30 against no range");
  }
}

// Lights around one point at distances and ranges drawn from [0.1, 2], none within 1e-3 of its
// range's end; two without a range.
Scene lights_around(std::mt19937& rng, const Vec3& at) {
  std::vector<Light> lights = {point({at[0], at[1], at[2] + 3.0f}, 0.0f, {1, 1, 1}, {0, 0, 0.5f}),
                               directional({-0.2f, 0.1f, -1.0f})};
  while (lights.size() < 14) {
    std::normal_distribution<float> gauss;
    Vec3 dir{gauss(rng), gauss(rng), gauss(rng)};
    const float len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const float dist = uniform(rng, 0.1f, 2.0f);
    const Vec3 pos{at[0] + dir[0] / len * dist, at[1] + dir[1] / len * dist,
                   at[2] + dir[2] / len * dist};
    const float range = uniform(rng, 0.1f, 2.0f);
    if (std::abs(distance(pos, at[0], at[1], at[2]) / range - 1.0) < 1e-3) continue;
    if (lights.size() % 3 == 0)
      lights.push_back(spot(pos, {-dir[0], -dir[1], -dir[2]}, 50.0f, 1.5f, range, {2, 2, 2},
                            {0.1f, 0.1f, 0.1f}));
    else
      lights.push_back(point(pos, range, {1, 2, 3}, {0.5f, 0.2f, 0.1f}, {0.1f, 0, 0.1f}));
  }
  return scene_of(lights, SpecularModel::Blinn);
}

// Tiles of zero size: a single sample, and a thousand samples at one point with different normals.
// Their bounding box is that point, so the list at T = 0 is exactly the lights that reach it.
TEST_P(CullEdges, ZeroSizeTiles) {
  std::mt19937 rng(303);
  const Vec3 at{0.25f, -0.5f, 0.125f};
  const Scene scene = lights_around(rng, at);
  const std::uint32_t want = lights_reaching_box(scene, at, at);
  for (std::size_t n : {std::size_t{1}, std::size_t{1000}}) {
    SampleBuffer s = test::random_samples(rng, n, 3);
    std::fill(s.px.begin(), s.px.end(), at[0]);
    std::fill(s.py.begin(), s.py.end(), at[1]);
    std::fill(s.pz.begin(), s.pz.end(), at[2]);
    auto p =
        prepare(scene, facing_the_eye(scene, std::move(s)), 0, 0, {kThresholds[1], kThresholds[2]});
    const std::vector<Shaded> runs = check(*p);
    if (n == 1) EXPECT_EQ(runs[0].stats.tiles, 1u);
    expect_every_count(*p, runs[0], want, describe(*p, options(*p)) + ", T = 0");
  }
}

// Every light's range ends short of the sample cube: every list is empty, diffuse and specular are
// exactly 0 (each window is exactly 0), and what remains is emission and k_a c_a, as the reference
// has it.
TEST_P(CullEdges, NoLightInReachLeavesAmbientAndEmission) {
  std::mt19937 rng(304);
  std::vector<Light> lights;
  for (int j = 0; j < 30; ++j) {
    Vec3 pos{uniform(rng, -4, 4), uniform(rng, -4, 4), uniform(rng, -4, 4)};
    if (distance_to_cube(pos) < 1.0) pos[2] = pos[2] < 0 ? pos[2] - 3.0f : pos[2] + 3.0f;
    const float range = static_cast<float>(distance_to_cube(pos) * uniform(rng, 0.5f, 0.95f));
    if (j % 2)
      lights.push_back(spot(pos, {-pos[0], -pos[1], -pos[2]}, 40.0f, 1.0f, range, {5, 5, 5},
                            {0.5f, 0.5f, 0.5f}));
    else
      lights.push_back(point(pos, range, {5, 5, 5}, {0, 0, 1}, {0.5f, 0.5f, 0.5f}));
  }
  const Scene scene = scene_of(lights);
  for (bool image : {false, true}) {
    SampleBuffer s = image ? image_samples(rng, 32, 32, 3) : test::random_samples(rng, 1024, 3);
    auto p = prepare(scene, std::move(s), image ? 32 : 0, 64);
    const std::vector<Shaded> runs = check(*p);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Shaded& r = runs[k];
      const bool unculled = k + 1 == runs.size();
      const std::string what = describe(*p, options(*p)) + (unculled ? ", unculled" : "");
      expect_every_count(*p, r, unculled ? 30u : 0u, what);
      for (int t : {kDiffuse, kSpecular})
        for (float v : r.out[t]) ASSERT_EQ(v, 0.0f) << kTermNames[t] << ", " << what;
    }
    EXPECT_EQ(runs[0].stats.mean_lights, 0.0);
  }
}

// Spots whose cone touches the sample cube [-1, 1]^3 at one edge point: apex (0, 0, 2), axis +x.
// Over the cube the angle to the axis is smallest at (1, 0, 1), exactly 45 degrees, so a cutoff of
// 45 grazes the cube, 44.9 misses it and 45.1 enters it. Half the samples crowd that corner, some
// exactly on the edge x = z = 1; tiles of 16.
TEST_P(CullEdges, SpotConesGrazingTheSamples) {
  std::mt19937 rng(305);
  const Vec3 apex{0, 0, 2};
  std::vector<Light> lights = {directional({0.1f, 0.1f, -1.0f}, {0.2f, 0.2f, 0.2f})};
  for (float cutoff : {44.9f, 45.0f, 45.1f})
    lights.push_back(spot(apex, {1, 0, 0}, cutoff, 2.0f, 0.0f, {20, 20, 20}, {0.5f, 0.5f, 0.5f}));
  const Scene scene = scene_of(lights);
  SampleBuffer s = test::random_samples(rng, 1024, 3);
  for (std::size_t i = 512; i < 1024; ++i) {
    const bool on_edge = i % 8 == 0;
    s.px[i] = on_edge ? 1.0f : uniform(rng, 0.9f, 1.0f);
    s.py[i] = uniform(rng, -0.1f, 0.1f);
    s.pz[i] = on_edge ? 1.0f : uniform(rng, 0.9f, 1.0f);
    // Facing the apex, so that the cone's light is seen.
    s.nx[i] = apex[0] - s.px[i] + uniform(rng, -0.3f, 0.3f);
    s.ny[i] = apex[1] - s.py[i] + uniform(rng, -0.3f, 0.3f);
    s.nz[i] = apex[2] - s.pz[i] + uniform(rng, -0.3f, 0.3f);
  }
  auto p = prepare(scene, std::move(s), 0, 16, {kThresholds[1], kThresholds[2]});
  const std::vector<Shaded> runs = check(*p);
  // No light here has a range: T = 0 evaluates all of them.
  expect_every_count(*p, runs[0], 4, describe(*p, options(*p)) + ", T = 0");
}

// Samples about 1e6 from every light: ranged lights miss every tile, lights without a range are
// never left out at T = 0, and for T > 0 what they add at that distance decides.
TEST_P(CullEdges, SamplesFarFromEveryLight) {
  std::mt19937 rng(306);
  std::vector<Light> lights = {directional({0.3f, -0.2f, -1.0f})};
  const Vec3 attenuations[] = {{1, 0, 0}, {0, 0, 1}, {1, 0.1f, 0.01f}, {0.5f, 1, 0}};
  for (int j = 0; j < 4; ++j)
    lights.push_back(point({uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)}, 0.0f,
                           {2, 2, 2}, attenuations[j], {0.1f, 0.1f, 0.1f}));
  for (int j = 0; j < 10; ++j)
    lights.push_back(point({uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)}, 5.0f,
                           {2, 2, 2}, attenuations[j % 4], {0.1f, 0.1f, 0.1f}));
  const Scene scene = scene_of(lights, SpecularModel::Phong, {1e6f, 1e6f, 1e6f + 10.0f});
  SampleBuffer s = test::random_samples(rng, 512, 3);
  for (auto* v : {&s.px, &s.py, &s.pz})
    for (float& f : *v) f += 1e6f;
  auto p = prepare(scene, std::move(s), 0, 64, {kThresholds[1], kThresholds[2]});
  const std::vector<Shaded> runs = check(*p);
  expect_every_count(*p, runs[0], 5, describe(*p, options(*p)) + ", T = 0");
}

// Masked-out samples (holding NaN, as background may) and non-finite samples under ShadeAsZero get
// 0 and evaluate no light, in any tile; neither may disturb the tiles' bounds for the others.
TEST_P(CullEdges, MaskedOutAndNonFiniteSamples) {
  SweepCase& sc = sweep_case(64, true);
  for (auto& set : sc.sets) {
    SampleBuffer s = set->samples;
    const std::size_t n = s.size();
    s.mask.assign(n, 1);
    for (std::size_t i = 0; i < n; i += 3) s.mask[i] = 0;
    for (std::size_t i = 0; i < n; i += 9) s.px[i] = kNaN;
    for (std::size_t i = 3; i < n; i += 27) s.pz[i] = 1e30f;
    s.py[5] = kInf;
    s.nz[n / 2 + 1] = kNaN;
    s.px[n - 1] = -kInf;
    auto p = prepare(*sc.scene, std::move(s), set->image_width, set->tile_size,
                     {kThresholds[1], kThresholds[2]});
    ASSERT_EQ(p->shaded, n - (n + 2) / 3 - 3);
    ShadeOptions o = options(*p);
    o.nonfinite = NonFinitePolicy::ShadeAsZero;
    const std::vector<Shaded> runs = check_thresholds(*p, o, kAllThresholds, true);
    for (const Shaded& r : runs) EXPECT_EQ(r.stats.nonfinite_samples, 3u) << describe(*p, o);
  }
}

// Lights so dim that all of them together stay far within T: 100 point lights of colour 1e-7,
// constant attenuation, no ambient. Each adds at most 1e-7 * (k_d + k_s) <= 1.5e-7 per channel
// (the largest k_d + k_s of some_materials() is 1.5), 1.5e-5 together, a 65th of T = 1/1024: every
// tile leaves all of them out, whatever order it weighs them in, and keeps the directional light.
TEST_P(CullEdges, DimLightsWhoseBoundsFitInTAreLeftOut) {
  std::mt19937 rng(307);
  std::vector<Light> lights = {directional({0.2f, 0.3f, -1.0f})};
  for (int j = 0; j < 100; ++j)
    lights.push_back(point({uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)}, 0.0f,
                           {1e-7f, 1e-7f, 1e-7f}));
  const Scene scene = scene_of(lights);
  for (const Material& m : scene.materials())
    for (int c = 0; c < 3; ++c) ASSERT_LE(m.diffuse[c] + m.specular[c], 1.5f);
  for (bool image : {false, true}) {
    SampleBuffer s = image ? image_samples(rng, 32, 32, 3) : test::random_samples(rng, 1024, 3);
    auto p = prepare(scene, std::move(s), image ? 32 : 0, 64);
    const std::vector<Shaded> runs = check(*p, {0.0, 1.0 / 1024.0});
    const std::string what = describe(*p, options(*p));
    expect_every_count(*p, runs[0], 101, what + ", T = 0");
    expect_every_count(*p, runs[1], 1, what + ", T = 1/1024");
  }
}

// Samples on the plane z = 0 with normals exactly +z; eight lights above it and eight 2 to 3 below,
// none with an ambient colour. The lights below are behind every sample, so with the normal cone
// (the default) every tile leaves them out for T > 0; each light above adds at least
// 5 * 0.3 * 0.16 = 0.24 (colour, smallest k_d, n.L at height 0.5 and 3 away) and stays.
TEST_P(CullEdges, NormalConeLeavesOutLightsBehindEverySample) {
  std::mt19937 rng(308);
  std::vector<Light> lights;
  for (int j = 0; j < 16; ++j) {
    const float z = j < 8 ? uniform(rng, 0.5f, 2.0f) : uniform(rng, -3.0f, -2.0f);
    lights.push_back(point({uniform(rng, -1, 1), uniform(rng, -1, 1), z}, 0.0f, {5, 5, 5}));
  }
  const Scene scene = scene_of(lights, SpecularModel::Blinn);
  const SampleBuffer s = plane_samples(rng, 32, 32, {0, 0, 1}, 0.0f);
  for (std::size_t width : {std::size_t{0}, std::size_t{32}}) {
    auto p = prepare(scene, s, width, 64, {kThresholds[1]});
    ShadeOptions o = options(*p);
    const std::vector<Shaded> runs = check_thresholds(*p, o, {0.0, 1.0 / 1024.0}, true);
    expect_every_count(*p, runs[1], 8, describe(*p, o) + ", T = 1/1024");
    o.cull_normal_cone = false;
    o.cull_threshold = 1.0 / 1024.0;
    check_culled(*p, o, shade(scene, p->samples, o), runs.back(), &runs[0], nullptr);
  }
}

INSTANTIATE_TEST_SUITE_P(AllModes, CullEdges,
                         testing::Values(Mode{Precision::Reference, KernelShape::Vector},
                                         Mode{Precision::Reference, KernelShape::Scalar},
                                         Mode{Precision::Precise, KernelShape::Vector},
                                         Mode{Precision::Precise, KernelShape::Scalar},
                                         Mode{Precision::Fast, KernelShape::Vector},
                                         Mode{Precision::Fast, KernelShape::Scalar}),
                         mode_name);

// ---------------------------------------------------------------------------------------------
// Tile sizes, half storage, rejected options (precise, vector shape)

// Every allowed tile size, 16 to 4096, on 4099 samples (Morton) and a 64 x 64 image: within the
// bound, and the lists as above.
TEST(Cull, EveryTileSizeFrom16To4096) {
  const Scene scene = random_culling_scene(400, 64, true, SpecularModel::Phong);
  std::mt19937 rng(401);
  std::unique_ptr<Prepared> sets[] = {
      prepare(scene, test::random_samples(rng, 4099, 5), 0, 16, {kThresholds[1]}),
      prepare(scene, image_samples(rng, 64, 64, 5), 64, 16, {kThresholds[1]})};
  for (auto& p : sets) {
    for (unsigned tile = 16; tile <= 4096; tile *= 2) {
      p->tile_size = tile;
      ShadeOptions o = options_for(*p, Precision::Precise, KernelShape::Vector);
      o.specialise = Specialise::Never;
      check_thresholds(*p, o, {0.0, 1.0 / 1024.0}, false);
    }
  }
}

// cull_tile_size 0 picks 256: the same tiles, hence the same bits.
TEST(Cull, TileSizeZeroIs256) {
  SweepCase& sc = sweep_case(64, true);
  for (auto& set : sc.sets) {
    ShadeOptions o = options_for(*set, Precision::Precise, KernelShape::Vector);
    o.specialise = Specialise::Never;
    o.cull_threshold = 1.0 / 1024.0;
    o.cull_tile_size = 0;
    const Shaded a = shade(*sc.scene, set->samples, o);
    o.cull_tile_size = 256;
    const Shaded b = shade(*sc.scene, set->samples, o);
    for (int t = 0; t < 4; ++t) EXPECT_EQ(a.out[t], b.out[t]) << kTermNames[t];
    EXPECT_EQ(a.lights, b.lights);
    EXPECT_EQ(a.stats.tiles, b.stats.tiles);
    EXPECT_EQ(a.stats.cull_bound, b.stats.cull_bound);
  }
}

// A memory budget that splits the tiled samples into chunks (of 1024 samples here, the smallest
// chunk, a whole number of tiles, so tile t is the same samples whatever the chunking) gives the
// same bits as one dispatch, with tiles of 16 and 256 samples.
TEST(Cull, ChunkedDispatchGivesTheSameBitsAsOneChunk) {
  SweepCase& sc = sweep_case(64, true);
  for (auto& set : sc.sets) {
    ASSERT_GT(set->samples.size(), 1024u) << "a single chunk would prove nothing";
    for (unsigned tile : {16u, 256u}) {
      ShadeOptions o = options_for(*set, Precision::Precise, KernelShape::Vector);
      o.cull_threshold = 1.0 / 1024.0;
      o.cull_tile_size = tile;
      const Shaded whole = shade(*sc.scene, set->samples, o);
      o.memory_budget_bytes = 64 * 1024;  // under 1024 samples of inputs and outputs
      const Shaded chunked = shade(*sc.scene, set->samples, o);
      for (int t = 0; t < 4; ++t) EXPECT_EQ(whole.out[t], chunked.out[t]) << kTermNames[t];
      EXPECT_EQ(whole.lights, chunked.lights);
      EXPECT_EQ(whole.stats.cull_bound, chunked.stats.cull_bound);
      EXPECT_GT(whole.stats.tiles, 0u);
    }
  }
}

// Half storage: the samples are rounded to half before prepare(), as the library rounds them, so
// the counts refer to what the device shades; culled against unculled with half storage on both.
TEST(Cull, HalfStorage) {
  SweepCase& sc = sweep_case(64, true);
  for (auto& set : sc.sets) {
    SampleBuffer rounded = set->samples;
    for (auto* v : {&rounded.px, &rounded.py, &rounded.pz, &rounded.nx, &rounded.ny, &rounded.nz})
      for (float& f : *v) f = cl_half_to_float(cl_half_from_float(f, CL_HALF_RTE));
    auto p = prepare(*sc.scene, std::move(rounded), set->image_width, set->tile_size,
                     {kThresholds[1], kThresholds[2]});
    for (Precision precision : {Precision::Precise, Precision::Fast}) {
      ShadeOptions o = options_for(*p, precision, KernelShape::Vector);
      o.specialise = Specialise::Never;
      o.half_storage = true;
      check_thresholds(*p, o, kAllThresholds, false);
    }
  }
}

// Bad culling options are InputErrors raised before anything is written to any output.
TEST(Cull, BadTileSizeOrThresholdIsAnInputErrorWithNothingWritten) {
  SweepCase& sc = sweep_case(7, true);
  const Prepared& p = *sc.sets[0];
  auto expect_rejected = [&](ShadeOptions o, const std::string& what) {
    o.specialise = Specialise::Never;
    Shaded r;
    const Outputs out = outputs_of(r, p.samples.size(), false);
    EXPECT_THROW(shader().shade(*sc.scene, p.samples.view(), out, o), InputError) << what;
    for (int t = 0; t < 4; ++t)
      for (float v : r.out[t]) ASSERT_EQ(v, kUnwritten) << kTermNames[t] << " written, " << what;
    for (std::uint32_t v : r.lights) ASSERT_EQ(v, kUnwrittenCount) << "lights written, " << what;
  };
  ShadeOptions o = options_for(p, Precision::Precise, KernelShape::Auto);
  o.cull_threshold = 1.0 / 64.0;
  for (unsigned tile : {1u, 8u, 15u, 100u, 255u, 257u, 4097u, 8192u}) {
    o.cull_tile_size = tile;
    expect_rejected(o, "tile size " + std::to_string(tile));
  }
  o.cull_tile_size = 0;
  for (double T : {std::nan(""), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    o.cull_threshold = T;
    expect_rejected(o, "threshold " + std::to_string(T));
  }
}

}  // namespace
}  // namespace clshade
