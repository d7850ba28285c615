// Extreme inputs and edge cases of the shading model in every precision mode, kernel shape and
// storage, each held to its mode's documented bound against the double reference or to the exact
// value the documented policy gives (docs/NUMERICS.md names the test of each case).
#include <CL/cl_half.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"
#include "context_impl.hpp"
#include "program_cache.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

Context& context() { return test::context(); }

constexpr float kFltMax = std::numeric_limits<float>::max();
constexpr float kFltMin = std::numeric_limits<float>::min();
constexpr float kHalfMax = 65504.0f;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Mode {
  Precision precision;
  KernelShape shape;
  bool half;
  bool specialise;  // the scene-specialised kernel (the default) or the generic one
};

std::string mode_name(const testing::TestParamInfo<Mode>& info) {
  return std::string(to_string(info.param.precision)) + "_" + to_string(info.param.shape) +
         (info.param.half ? "_half" : "") + (info.param.specialise ? "" : "_generic");
}

// Every precision and shape, with both kernels; half storage with the float precisions when
// `half_too`; only those modes for which `keep` holds.
template <typename Keep>
std::vector<Mode> modes_where(bool half_too, Keep keep) {
  std::vector<Mode> out;
  for (bool specialise : {true, false})
    for (bool half : {false, true})
      for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast})
        for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar}) {
          const Mode m{p, shape, half, specialise};
          if ((half && (!half_too || p == Precision::Reference)) || !keep(m)) continue;
          out.push_back(m);
        }
  return out;
}
std::vector<Mode> all_modes(bool half_too) {
  return modes_where(half_too, [](const Mode&) { return true; });
}

struct Sample {
  Vec3 p;
  Vec3 n;
  std::uint32_t material = 0;
};

enum Term { kRgb = 0, kAmbient = 1, kDiffuse = 2, kSpecular = 3 };
constexpr const char* kTermNames[] = {"rgb", "ambient", "diffuse", "specular"};
constexpr unsigned kAllTerms = 0xf;
constexpr unsigned term_bit(Term t) { return 1u << t; }

// The library's own rounding of an input to half storage: saturate, then round to nearest even.
float through_half(float v) {
  return cl_half_to_float(
      cl_half_from_float(std::min(std::max(v, -kHalfMax), kHalfMax), CL_HALF_RTE));
}

// One shading of `cases`, each repeated to fill whole vector groups so that every lane sees it.
struct Shaded {
  std::string label;
  std::vector<float> out[4];
  std::vector<double> rgb_double;  // Precision::Reference only
  ShadeStats stats;
  std::size_t cases = 0;
  std::size_t size() const { return out[0].size() / 3; }
  // Output of copy `i` (i indexes the repeated samples; it shows case i % cases).
  double get(Term t, std::size_t i, int c) const {
    if (t == kRgb && !rgb_double.empty()) return rgb_double[3 * i + c];
    return out[t][3 * i + c];
  }
};

// The double reference of each case, on the inputs the device sees (rounded to half with half
// storage), with each channel's term magnitude (test::term_magnitude).
struct Expected {
  std::vector<double> term[4];
  std::vector<double> magnitude;
};

Material material(Vec3 ka, Vec3 kd, Vec3 ks, float shininess, const std::string& name = "m") {
  Material m;
  m.name = name;
  m.ambient = ka;
  m.diffuse = kd;
  m.specular = ks;
  m.shininess = shininess;
  return m;
}

// A directional light shining from `towards` (the direction from the surface to the light).
Light directional(Vec3 towards, Vec3 colour = {1, 1, 1}) {
  Light l;
  l.type = LightType::Directional;
  l.direction = {-towards[0], -towards[1], -towards[2]};
  l.color = colour;
  return l;
}

Light point(Vec3 position, Vec3 colour, Vec3 attenuation, Vec3 ambient = {0, 0, 0}) {
  Light l;
  l.type = LightType::Point;
  l.position = position;
  l.color = colour;
  l.attenuation = attenuation;
  l.ambient = ambient;
  return l;
}

Light spot(Vec3 position, Vec3 direction, float cutoff, float exponent, Vec3 colour = {1, 1, 1},
           Vec3 ambient = {0, 0, 0}) {
  Light l = point(position, colour, {1, 0, 0}, ambient);
  l.type = LightType::Spot;
  l.direction = direction;
  l.cutoff = cutoff;
  l.exponent = exponent;
  return l;
}

Scene make_scene(Vec3 eye, std::vector<Material> materials, std::vector<Light> lights,
                 SpecularModel model = SpecularModel::Phong, bool clamp = false) {
  SceneDesc d;
  d.eye = eye;
  d.specular_model = model;
  d.clamp = clamp;
  d.materials = std::move(materials);
  d.lights = std::move(lights);
  return Scene(d);
}

SampleBuffer buffer(const std::vector<Sample>& cases, bool half) {
  SampleBuffer b;
  b.resize(cases.size());
  b.material.resize(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Sample& s = cases[i];
    float v[6] = {s.p[0], s.p[1], s.p[2], s.n[0], s.n[1], s.n[2]};
    if (half)
      for (float& f : v) f = through_half(f);
    b.px[i] = v[0];
    b.py[i] = v[1];
    b.pz[i] = v[2];
    b.nx[i] = v[3];
    b.ny[i] = v[4];
    b.nz[i] = v[5];
    b.material[i] = s.material;
  }
  return b;
}

using test::largest_exponent;

class ExtremesBase : public testing::TestWithParam<Mode> {
 public:
  Precision precision() const { return GetParam().precision; }
  bool half() const { return GetParam().half; }
  bool float_mode() const { return precision() != Precision::Reference; }

  ShadeOptions options() const {
    ShadeOptions o;
    o.precision = GetParam().precision;
    o.shape = GetParam().shape;
    o.half_storage = GetParam().half;
    o.specialise = GetParam().specialise ? Specialise::Always : Specialise::Never;
    return o;
  }

  // The documented bound of the mode (tests/shader_test.cpp states the same), for a channel
  // whose reference value is `want`:
  //   reference: 1e-12 relative to the channel's term magnitude, plus 16 * 2^-53 * p * |want|;
  //   precise:   64 * 2^-23 * (1 + p) * |want| + 2^-24, p the largest shininess or spot exponent;
  //   fast:      1/1024 absolute for |want| <= 1, 1e-3 relative above, plus 16 * 2^-24 * p *
  //   |want|; the p terms: the cosine under a power carries a few ulp of rounding in any arithmetic
  //   (the reference's own included), and x^p multiplies its relative error by p; they matter
  //   only for exponents beyond about 1e4 (docs/NUMERICS.md, "Exponents beyond 1e4");
  //   half storage adds one rounding of the output to half: 2^-11 relative, and 2^-25 absolute
  //   where the half is subnormal (the inputs' rounding is in the reference already).
  double bound(double want, double magnitude, double p) const {
    const double a = std::abs(want);
    double b = 0;
    switch (precision()) {
      case Precision::Reference:
        b = 1e-12 * magnitude + 16.0 * std::ldexp(1.0, -53) * p * a + 1e-300;
        break;
      case Precision::Precise:
        b = 64.0 * std::ldexp(1.0, -23) * (1.0 + p) * a + std::ldexp(1.0, -24);
        break;
      case Precision::Fast:
        b = (a <= 1.0 ? 1.0 / 1024.0 : 1e-3 * a) + 16.0 * std::ldexp(1.0, -24) * p * a;
        break;
    }
    if (half()) b += std::ldexp(a, -11) + std::ldexp(1.0, -25);
    return b;
  }

  // Shades `cases` twice: once with the material broadcast to every lane (one material), once
  // with a duplicate material table and alternating indices, so that the vector kernel gathers
  // per lane and takes its per-lane power (exp2/log2, or per-lane repeated squaring when every
  // shininess is an integer) instead of the uniform one.
  std::vector<Shaded> shade(const Scene& scene, const std::vector<Sample>& cases) const {
    return shade(scene, cases, options());
  }

  std::vector<Shaded> shade(const Scene& scene, const std::vector<Sample>& cases,
                            const ShadeOptions& o) const {
    std::vector<Shaded> runs;
    const std::size_t k = cases.size();
    // At least two whole groups of the widest vector (16), so the vector shape has no scalar tail.
    const std::size_t n = std::max<std::size_t>(32, (k + 15) / 16 * 16);
    for (bool gathered : {false, true}) {
      SceneDesc d = scene.desc();
      const std::uint32_t m = static_cast<std::uint32_t>(d.materials.size());
      if (gathered) {
        for (std::uint32_t j = 0; j < m; ++j) {
          Material copy = d.materials[j];
          copy.name += "_copy";
          d.materials.push_back(copy);
        }
      }
      const Scene s(d);
      SampleBuffer b;
      b.resize(n);
      b.material.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Sample& c = cases[i % k];
        b.px[i] = c.p[0];
        b.py[i] = c.p[1];
        b.pz[i] = c.p[2];
        b.nx[i] = c.n[0];
        b.ny[i] = c.n[1];
        b.nz[i] = c.n[2];
        b.material[i] = c.material + (gathered && i % 2 ? m : 0u);
      }
      Shaded r;
      r.label = gathered ? "gathered materials" : "one material per group";
      r.cases = k;
      for (auto& v : r.out) v.assign(3 * n, -1.0f);
      Outputs out;
      out.rgb = r.out[kRgb];
      out.ambient = r.out[kAmbient];
      out.diffuse = r.out[kDiffuse];
      out.specular = r.out[kSpecular];
      if (precision() == Precision::Reference) {
        r.rgb_double.assign(3 * n, -1.0);
        out.rgb_double = r.rgb_double;
      }
      r.stats = Shader(context()).shade(s, b.view(), out, o);
      if (o.shape == KernelShape::Vector) EXPECT_GT(r.stats.vector_width, 1u);
      runs.push_back(std::move(r));
    }
    return runs;
  }

  Expected reference(const Scene& scene, const std::vector<Sample>& cases) const {
    const SampleBuffer b = buffer(cases, half());
    Expected e;
    for (auto& t : e.term) t.resize(3 * cases.size());
    shade_reference(scene, b.view(), e.term[kRgb].data(), e.term[kAmbient].data(),
                    e.term[kDiffuse].data(), e.term[kSpecular].data());
    e.magnitude = test::term_magnitude(scene, b);
    return e;
  }

  // Every copy of every case, each channel of the terms in `terms`, within the mode's bound of
  // `want`. Returns the largest |got - want| / bound seen.
  double expect_near(const Scene& scene, const std::vector<Shaded>& runs, const Expected& want,
                     const std::string& what, unsigned terms = kAllTerms) const {
    const double p = largest_exponent(scene);
    double worst = 0;
    last_worst_abs = 0;
    std::size_t failures = 0;
    for (const Shaded& r : runs) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        const std::size_t k = i % r.cases;
        for (int t = 0; t < 4; ++t) {
          if (!(terms & (1u << t))) continue;
          // Float outputs of the reference precision are its doubles rounded once to float.
          const bool rounded = !(t == kRgb && !r.rgb_double.empty());
          for (int c = 0; c < 3; ++c) {
            double w = want.term[t][3 * k + c];
            const double got = r.get(static_cast<Term>(t), i, c);
            if (half()) w = std::min<double>(std::max<double>(w, -kHalfMax), kHalfMax);
            if (rounded && std::abs(w) > kFltMax) {
              // Beyond float: saturated or +inf (LightColoursNearFltMax states which); never NaN.
              if (std::isnan(got) || got < 0)
                if (failures++ < 10)
                  ADD_FAILURE() << what << ", " << r.label << ": " << kTermNames[t] << " of case "
                                << k << " channel " << c << " is " << got << " for " << w;
              continue;
            }
            double tol = bound(w, want.magnitude[3 * k + c], p);
            if (precision() == Precision::Reference && rounded)
              tol = std::max(tol, 1e-7 * std::abs(w)) + std::ldexp(1.0, -149);
            const double err = std::abs(got - w);
            last_worst_abs = std::max(last_worst_abs, err);
            if (err / tol > worst || std::isnan(err))
              worst = std::isnan(err) ? INFINITY : err / tol;
            if (!(err <= tol) && failures++ < 10) {
              ADD_FAILURE() << what << ", " << r.label << ": " << kTermNames[t] << " of case " << k
                            << " (copy " << i << ") channel " << c << ": device " << got
                            << ", reference " << w << ", |diff| " << err << " > bound " << tol;
            }
          }
        }
      }
    }
    EXPECT_EQ(failures, 0u) << what;
    return worst;
  }

  // The largest |got - want| of the last expect_near, for the measurements the tests print.
  mutable double last_worst_abs = 0;

  double expect_near_reference(const Scene& scene, const std::vector<Sample>& cases,
                               const std::string& what, unsigned terms = kAllTerms) const {
    return expect_near(scene, shade(scene, cases), reference(scene, cases), what, terms);
  }

  // Every copy of case `k`: term `t` exactly `want` (bit equality of the float output).
  static void expect_exact(const std::vector<Shaded>& runs, std::size_t k, Term t, Vec3 want,
                           const std::string& what) {
    std::size_t failures = 0;
    for (const Shaded& r : runs) {
      for (std::size_t i = k; i < r.size(); i += r.cases) {
        for (int c = 0; c < 3; ++c) {
          const float got = r.out[t][3 * i + c];
          if (!(got == want[c] || (std::isnan(got) && std::isnan(want[c]))) && failures++ < 5) {
            ADD_FAILURE() << what << ", " << r.label << ": " << kTermNames[t] << " of case " << k
                          << " (copy " << i << ") channel " << c << " is " << got << ", expected "
                          << want[c] << " exactly";
          }
        }
      }
    }
  }

  static void expect_all_exact(const std::vector<Shaded>& runs, std::size_t cases, Term t,
                               Vec3 want, const std::string& what) {
    for (std::size_t k = 0; k < cases; ++k) expect_exact(runs, k, t, want, what);
  }
};

// Cases that make sense with half storage too.
class Extremes : public ExtremesBase {};
// Cases whose inputs half storage cannot hold (beyond 65504 or below its subnormals).
class ExtremesFullStorage : public ExtremesBase {};
// Cases that fail today in some modes, each its own suite so that only those modes are disabled
// (the instantiations at the end of the file).
class BlinnHighShininessUpTo1e4 : public ExtremesBase {};
class HighShininess1e5To1e6 : public ExtremesBase {};
class SpotExponent1e4 : public ExtremesBase {};
class LightAtDistance1eMinus30 : public ExtremesBase {};
class LightAtDistance1e20 : public ExtremesBase {};

constexpr Vec3 kZero{0, 0, 0};

// --- Specular exponent edge cases -------------------------------------------------------------

TEST_P(Extremes, ShininessZeroGivesTheFullSpecularWhereverNDotLIsPositive) {
  // 0^0 = 1: with shininess 0 the specular factor is 1 whatever R.e (or n.h) is, including
  // R.e <= 0 where x is clamped to 0. k_s c is exact in float and half, so the term must be.
  const Material m = material(kZero, {0.5f, 0.5f, 0.5f}, {0.75f, 0.5f, 0.25f}, 0.0f);
  const Vec3 colour{1.0f, 0.5f, 2.0f};
  const Vec3 ks_c{0.75f, 0.25f, 0.5f};
  const std::vector<Sample> cases = {
      {{0, 0, 0}, {0, 0, 1}},
      {{0.5f, -0.25f, 0}, {0, 0, 1}},
      {{0, 0, 0}, {0, 0.6f, 0.8f}},
  };
  const Vec3 eyes[] = {
      {0, 0, 4},    // R.e = 1 for the light overhead
      {4, 0, 0},    // grazing: R.e = 0
      {0, 0, -4},   // below the surface: R.e = -1, and for Blinn L + e = 0
      {3, 0, 4},    // R.e = 0.8
      {0, -3, -4},  // the light's opposite for the tilted light
      {0, 0, 0},    // at the first sample: e = 0
  };
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    for (const Vec3& towards : {Vec3{0, 0, 1}, Vec3{0, 0.6f, 0.8f}}) {
      for (const Vec3& eye : eyes) {
        const Scene scene = make_scene(eye, {m}, {directional(towards, colour)}, model);
        const std::string what = std::string(to_string(model)) + ", light from (" +
                                 std::to_string(towards[1]) + ", " + std::to_string(towards[2]) +
                                 "), eye (" + std::to_string(eye[0]) + ", " +
                                 std::to_string(eye[1]) + ", " + std::to_string(eye[2]) + ")";
        const auto runs = shade(scene, cases);
        expect_all_exact(runs, cases.size(), kSpecular, ks_c, what);
        expect_near(scene, runs, reference(scene, cases), what);
      }
    }
  }
}

TEST_P(Extremes, NoSpecularOrDiffuseWhereNDotLIsZeroOrNegativeWhateverTheShininess) {
  // S = 0 when n.L <= 0, even where R.e > 0 and even for shininess 0 (the 0^0 rule applies
  // only where the light reaches the surface).
  const std::vector<Material> mats = {
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 0.0f, "s0"),
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 8.0f, "s8"),
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 0.5f, "s05"),
  };
  struct Setup {
    const char* what;
    Vec3 eye;
    Light light;
  };
  const Setup setups[] = {
      // n.L exactly 0: light along the tangent; R = -L, and the eye on R's side: R.e > 0.
      {"directional light in the tangent plane", {-4, 0, 1}, directional({1, 0, 0})},
      {"point light in the tangent plane", {-3, -1, 1}, point({2, 1, 0}, {1, 1, 1}, {1, 0, 0})},
      // n.L = -0.8 with the eye at the mirror direction R: R.e = 1.
      {"light below the surface, eye at R", {0, -3, -4}, directional({0, 0.6f, -0.8f})},
  };
  const std::vector<Sample> cases = {
      {{0, 0, 0}, {0, 0, 1}, 0}, {{0, 0, 0}, {0, 0, 1}, 1}, {{0, 0, 0}, {0, 0, 1}, 2}};
  for (const Setup& s : setups) {
    const Scene scene = make_scene(s.eye, mats, {s.light});
    const auto runs = shade(scene, cases);
    expect_all_exact(runs, cases.size(), kDiffuse, kZero, s.what);
    expect_all_exact(runs, cases.size(), kSpecular, kZero, s.what);
    expect_near(scene, runs, reference(scene, cases), s.what);
  }
}

TEST_P(Extremes, SpecularNeverExceedsKsTimesTheLightWhenRDotERoundsAboveOne) {
  // Normals set to the bisector of L and e (computed in double, then rounded to float) put R
  // on e and h on n: the float R.e and n.h land within a few ulp of 1, on either side. x is
  // clamped to [0, 1], so x^p <= 1 and the term stays at most k_s c, here exact in float.
  const Vec3 eye{0.3f, 0.2f, 5.0f};
  const Vec3 light_pos{1.5f, -1.0f, 3.0f};
  const Vec3 colour{1.0f, 0.5f, 0.25f};
  const Vec3 ks_c{1.0f, 0.25f, 0.1875f};
  std::mt19937 rng(101);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Sample> cases;
  for (int i = 0; i < 256; ++i) {
    Sample s;
    s.p = {u(rng), u(rng), 0.25f * u(rng)};
    double l[3], e[3], h[3], ll = 0, ee = 0, hh = 0;
    for (int k = 0; k < 3; ++k) {
      l[k] = static_cast<double>(light_pos[k]) - s.p[k];
      e[k] = static_cast<double>(eye[k]) - s.p[k];
      ll += l[k] * l[k];
      ee += e[k] * e[k];
    }
    for (int k = 0; k < 3; ++k) {
      h[k] = l[k] / std::sqrt(ll) + e[k] / std::sqrt(ee);
      hh += h[k] * h[k];
    }
    for (int k = 0; k < 3; ++k) s.n[k] = static_cast<float>(h[k] / std::sqrt(hh));
    cases.push_back(s);
  }
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    for (float p : {1e6f, 2e5f, 256.0f}) {
      const Material m = material(kZero, kZero, {1.0f, 0.5f, 0.75f}, p);
      const Scene scene = make_scene(eye, {m}, {point(light_pos, colour, {1, 0, 0})}, model);
      const auto runs = shade(scene, cases);
      std::size_t failures = 0, at_peak = 0;
      for (const Shaded& r : runs) {
        for (std::size_t i = 0; i < r.size(); ++i) {
          for (int c = 0; c < 3; ++c) {
            const float got = r.out[kSpecular][3 * i + c];
            if (got >= 0.5f * ks_c[c]) ++at_peak;
            if (!(got >= 0.0f && got <= ks_c[c]) && failures++ < 5)
              ADD_FAILURE() << to_string(model) << " p = " << p << ", " << r.label << ": sample "
                            << i % r.cases << " channel " << c << " specular " << got
                            << " exceeds k_s c = " << ks_c[c];
          }
        }
      }
      EXPECT_EQ(failures, 0u);
      std::printf("  %s p = %g: %zu of %zu specular channels at least half of k_s c\n",
                  to_string(model), p, at_peak, runs.size() * runs[0].size() * 3);
    }
  }
}

// Coordinates for the sweeps: the axis frame, where the geometry below is exact in float and
// x comes out of the kernel nearly exact, or a generic rotation, where every coordinate and dot
// product rounds as in a real scene.
struct Frame {
  const char* name;
  double m[3][3];
  Vec3 operator()(double x, double y, double z) const {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = static_cast<float>(m[i][0] * x + m[i][1] * y + m[i][2] * z);
    return v;
  }
};

std::vector<Frame> sweep_frames() {
  Frame tilted{"tilted frame", {}};
  // Rodrigues' rotation by 0.7 radians about (1, 2, 3) / sqrt(14).
  const double k[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
  const double c = std::cos(0.7), s = std::sin(0.7);
  const double kx[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      tilted.m[i][j] = (i == j ? c : 0) + s * kx[i][j] + (1 - c) * k[i] * k[j];
  return {Frame{"axis frame", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, tilted};
}

// Samples whose x = R.e (Phong) falls with 1 - x spaced evenly up to 200 / p, so that x^p goes
// from 1 to e^-200 (below FLT_MIN), or for p below 200 down to x = 0.001: a light straight above
// the sample plane, n = up, the eye 4 above the origin, the sample at radius r sees R.e =
// cos(atan(r / 4)); Blinn's n.h is the cosine of half that angle. Neighbouring samples are at least
// 50 ulp of 1 apart in x, more than the rounding of x, so a correct kernel is monotone along the
// sweep.
struct Sweep {
  Vec3 eye, up;
  std::vector<Sample> cases;
};

Sweep highlight_sweep(double p, const Frame& f, int steps = 64) {
  Sweep w{f(0, 0, 4), f(0, 0, 1), {}};
  for (int k = 0; k <= steps; ++k) {
    const double u = std::min(200.0 / p, 0.999) * k / steps;
    w.cases.push_back({f(4.0 * std::tan(std::acos(1.0 - u)), 0, 0), f(0, 0, 1)});
  }
  return w;
}

void sweep_is_finite_monotone_and_below_ks_c(const ExtremesBase& t,
                                             const std::vector<float>& exponents) {
  for (const Frame& f : sweep_frames()) {
    for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
      for (float p : exponents) {
        const Sweep w = highlight_sweep(p, f);
        const Material m = material(kZero, kZero, {1, 1, 1}, p);
        const Scene scene = make_scene(w.eye, {m}, {directional(w.up)}, model);
        const auto runs = t.shade(scene, w.cases);
        std::size_t failures = 0;
        for (const Shaded& r : runs) {
          for (std::size_t i = 0; i < r.size(); ++i) {
            const float s = r.out[kSpecular][3 * i];
            const bool ok = std::isfinite(s) && s >= 0.0f && s <= 1.0f &&
                            (i % r.cases == 0 || s <= r.out[kSpecular][3 * (i - 1)]);
            if (!ok && failures++ < 5)
              ADD_FAILURE() << f.name << ", " << to_string(model) << " p = " << p << ", " << r.label
                            << ": step " << i % r.cases << " gives " << s << " after "
                            << (i % r.cases ? r.out[kSpecular][3 * (i - 1)] : 1.0f);
          }
        }
        EXPECT_EQ(failures, 0u);
      }
    }
  }
}

TEST_P(Extremes, HighShininessSweepIsFiniteMonotoneAndBelowKsC) {
  sweep_is_finite_monotone_and_below_ks_c(*this, {1e3f, 3162.5f, 1e4f, 1e5f, 1e6f});
}

void high_shininess_sweep_within_bound(const ExtremesBase& t, SpecularModel model,
                                       const std::vector<float>& exponents) {
  for (const Frame& f : sweep_frames()) {
    for (float p : exponents) {
      const Sweep w = highlight_sweep(p, f);
      const Material m = material(kZero, kZero, {1, 1, 1}, p);
      const Scene scene = make_scene(w.eye, {m}, {directional(w.up)}, model);
      const double worst = t.expect_near_reference(
          scene, w.cases,
          std::string(f.name) + ", " + to_string(model) + " shininess " + std::to_string(p));
      std::printf("  %s, %s p = %g: worst error %.3g of the bound (%.3g absolute)\n", f.name,
                  to_string(model), p, worst, t.last_worst_abs);
    }
  }
}

const std::vector<float> kUpTo1e4 = {1e3f, 3162.5f, 1e4f};
// The split power takes the non-integer exponents from about 11 to 512 in fast, from about 20
// in precise (host/lib/power_fit.hpp), by fits of degree 3 to 5: the same sweeps there, from
// the peak to e^-200, in every mode (fast's degree 5 at 11.5 and 4 at 20.5, precise's 5 at 20.5
// and 4 at 31.5, both modes' 3 from 100.3 on).
const std::vector<float> kSplitPowerRange = {11.5f, 20.5f, 31.5f, 100.3f, 255.5f, 511.9f};

TEST_P(Extremes, NonIntegerShininessOfTheSplitPowerRangeIsFiniteMonotoneAndBelowKsC) {
  sweep_is_finite_monotone_and_below_ks_c(*this, kSplitPowerRange);
}

TEST_P(Extremes, NonIntegerShininessOfTheSplitPowerRangeIsWithinTheBound) {
  high_shininess_sweep_within_bound(*this, SpecularModel::Phong, kSplitPowerRange);
  high_shininess_sweep_within_bound(*this, SpecularModel::Blinn, kSplitPowerRange);
}
const std::vector<float> k1e5To1e6 = {1e5f, 1e6f};

TEST_P(Extremes, PhongHighShininessUpTo1e4IsWithinTheBound) {
  high_shininess_sweep_within_bound(*this, SpecularModel::Phong, kUpTo1e4);
}

TEST_P(BlinnHighShininessUpTo1e4, IsWithinTheBound) {
  high_shininess_sweep_within_bound(*this, SpecularModel::Blinn, kUpTo1e4);
}

// Above 1e4 a one-ulp difference in x between two correct evaluations moves x^p by p ulp
// relative: 6% at p = 1e6 in float, 1e-10 in double. Only the precise bound grows with p.
TEST_P(HighShininess1e5To1e6, PhongIsWithinTheBound) {
  high_shininess_sweep_within_bound(*this, SpecularModel::Phong, k1e5To1e6);
}

TEST_P(HighShininess1e5To1e6, BlinnIsWithinTheBound) {
  high_shininess_sweep_within_bound(*this, SpecularModel::Blinn, k1e5To1e6);
}

TEST_P(Extremes, ResultsBelowFltMinAreZeroOrDenormalNeverNaN) {
  // Products far below FLT_MIN from each place they can arise: a tiny light times a tiny
  // material factor, a huge attenuation denominator, repeated squaring and the general power.
  const Material tiny = material(kZero, {1e-20f, 1e-20f, 1e-20f}, kZero, 0.0f, "tiny");
  const Material shiny130 = material(kZero, kZero, {1, 1, 1}, 130.0f, "p130");
  const Material shiny200 = material(kZero, kZero, {1, 1, 1}, 200.0f, "p200");
  const Material shiny1000 = material(kZero, kZero, {1, 1, 1}, 1000.5f, "p1000");
  const Material matte = material(kZero, {1, 1, 1}, kZero, 0.0f, "matte");
  // The eye 60 degrees off the normal: R.e = 0.5 for the light overhead.
  const Vec3 eye{3.4641016f, 0, 2};
  const std::vector<Sample> at_origin = {{{0, 0, 0}, {0, 0, 1}}};
  struct Setup {
    const char* what;
    Material m;
    Light light;
  };
  const Setup setups[] = {
      {"1e-30 light times 1e-20 diffuse", tiny, directional({0, 0, 1}, {1e-30f, 1e-30f, 1e-30f})},
      {"0.5^130 by repeated squaring", shiny130, directional({0, 0, 1})},
      {"0.5^200 by repeated squaring", shiny200, directional({0, 0, 1})},
      {"0.5^1000.5 by exp2(p log2 x)", shiny1000, directional({0, 0, 1})},
      {"attenuation 1e-38 times a 1e-5 light", matte,
       point({0, 0, 1e19f}, {1e-5f, 1e-5f, 1e-5f}, {0, 0, 1})},
      {"attenuation 1e-40 (k_q d^2 = 1e40)", matte, point({0, 0, 1e5f}, {1, 1, 1}, {0, 0, 1e30f})},
  };
  for (const Setup& s : setups) {
    const Scene scene = make_scene(eye, {s.m}, {s.light});
    const auto runs = shade(scene, at_origin);
    const Expected want = reference(scene, at_origin);
    std::size_t zeros = 0, denormals = 0;
    for (const Shaded& r : runs) {
      for (int t = 0; t < 4; ++t) {
        for (std::size_t k = 0; k < r.out[t].size(); ++k) {
          const float got = r.out[t][k];
          const double ref = want.term[t][k % 3];
          EXPECT_TRUE(std::isfinite(got) && got >= 0.0f) << s.what << ": " << got;
          if (ref >= kFltMin || ref == 0) continue;
          if (got == 0.0f) ++zeros;
          if (got != 0.0f && got < kFltMin) ++denormals;
          // Float modes may flush (-cl-denorms-are-zero); nothing tiny becomes normal.
          if (float_mode()) EXPECT_LT(got, kFltMin) << s.what << ": " << got << " for " << ref;
        }
      }
    }
    expect_near(scene, runs, want, s.what);
    std::printf("  %s: reference %.3g; device gave %zu zeros and %zu denormals\n", s.what,
                std::max(want.term[kDiffuse][0], want.term[kSpecular][0]), zeros, denormals);
  }
}

// --- Degenerate geometry ----------------------------------------------------------------------

TEST_P(Extremes, LightExactlyAtTheSampleHasNoDirectionButKeepsItsAmbient) {
  // L = 0: no diffuse and no specular (n.L = 0, even with shininess 0); the light's ambient
  // counts with att = 1 / max(denominator, FLT_MIN), 2^126 when the denominator is 0 (for a
  // spot light only without a cone: cs = 0 is outside every cone).
  const std::vector<Material> mats = {
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 0.0f, "s0"),
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 8.0f, "s8"),
  };
  const Vec3 at{0.5f, -0.25f, 1.0f};
  const Vec3 ambient{std::ldexp(1.0f, -120), 0.25f, 0.0f};
  const std::vector<Sample> cases = {{at, {0, 0, 1}, 0}, {at, {0, 0, 1}, 1}, {at, {1, 0, 0}, 0}};
  const float cap = half() ? kHalfMax : kInf;
  struct Setup {
    const char* what;
    Light light;
    Vec3 ambient_want;
  };
  Light spot45 = spot(at, {0, 0, -1}, 45, 2, {1, 1, 1}, ambient);
  Light spot90 = spot(at, {0, 0, -1}, 90, 0, {1, 1, 1}, ambient);
  Light spot180 = spot(at, {0, 0, -1}, 180, 2, {1, 1, 1}, ambient);
  spot180.attenuation = {0, 0, 1};
  const Setup setups[] = {
      // 0.5 * 2^-120 * 2^126 = 32 and 0.5 * 0.25 * 2^126 = 2^123 (half saturates).
      {"point light, attenuation (0, 0, 1)",
       point(at, {1, 1, 1}, {0, 0, 1}, ambient),
       {32.0f, std::min(std::ldexp(1.0f, 123), cap), 0.0f}},
      {"point light, attenuation (1, 0, 0)",
       point(at, {1, 1, 1}, {1, 0, 0}, ambient),
       {std::ldexp(1.0f, -121), 0.125f, 0.0f}},
      {"spot light, cutoff 45", spot45, kZero},
      {"spot light, cutoff 90, exponent 0", spot90, kZero},
      {"spot light without a cone", spot180, {32.0f, std::min(std::ldexp(1.0f, 123), cap), 0.0f}},
  };
  for (const Setup& s : setups) {
    const Scene scene = make_scene({0, 0, 4}, mats, {s.light});
    const auto runs = shade(scene, cases);
    Vec3 amb = s.ambient_want;
    // Half storage has no 2^-121: it is below the smallest half subnormal.
    if (half()) amb[0] = through_half(amb[0]);
    expect_all_exact(runs, cases.size(), kDiffuse, kZero, s.what);
    expect_all_exact(runs, cases.size(), kSpecular, kZero, s.what);
    expect_all_exact(runs, cases.size(), kAmbient, amb, s.what);
    expect_near(scene, runs, reference(scene, cases), s.what);
  }
}

TEST_P(Extremes, EyeExactlyAtTheSample) {
  // e = 0: Phong's R.e is 0, so S = 0^p (0, or 1 for shininess 0); Blinn's h is L, so
  // S = (n.L)^p.
  const std::vector<Material> mats = {
      material(kZero, {0.5f, 0.5f, 0.5f}, {0.75f, 0.5f, 0.25f}, 8.0f, "s8"),
      material(kZero, {0.5f, 0.5f, 0.5f}, {0.75f, 0.5f, 0.25f}, 0.0f, "s0"),
      material(kZero, {0.5f, 0.5f, 0.5f}, {0.75f, 0.5f, 0.25f}, 7.5f, "s7.5"),
  };
  const Vec3 colour{1.0f, 0.5f, 2.0f};
  const std::vector<Sample> cases = {
      {{0, 0, 0}, {0, 0, 1}, 0}, {{0, 0, 0}, {0, 0, 1}, 1}, {{0, 0, 0}, {0, 0, 1}, 2}};
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    const Scene scene = make_scene({0, 0, 0}, mats, {directional({0, 0.6f, 0.8f}, colour)}, model);
    const std::string what = std::string(to_string(model)) + ", eye at the sample";
    const auto runs = shade(scene, cases);
    if (model == SpecularModel::Phong) {
      expect_exact(runs, 0, kSpecular, kZero, what);
      expect_exact(runs, 2, kSpecular, kZero, what);
    }
    expect_exact(runs, 1, kSpecular, {0.75f, 0.25f, 0.5f}, what);
    expect_near(scene, runs, reference(scene, cases), what);
  }
}

TEST_P(Extremes, ZeroNormalGetsAmbientOnly) {
  const std::vector<Material> mats = {
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 0.0f, "s0"),
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 16.0f, "s16"),
  };
  const Scene scene = make_scene(
      {0, 0, 4}, mats,
      {point({1, 0, 1}, {1, 1, 1}, {1, 0, 1}, {0.25f, 0.25f, 0.25f}), directional({0, 0, 1})});
  const std::vector<Sample> cases = {
      {{0, 0, 0}, {0, 0, 0}, 0}, {{0, 0, 0}, {-0.0f, 0, -0.0f}, 0}, {{0, 0, 0}, {0, 0, 0}, 1}};
  const auto runs = shade(scene, cases);
  expect_all_exact(runs, cases.size(), kDiffuse, kZero, "zero normal");
  expect_all_exact(runs, cases.size(), kSpecular, kZero, "zero normal");
  expect_near(scene, runs, reference(scene, cases), "zero normal");
}

// The normal s (1, 2, 2), scaled exactly (2 s is exact in binary), so its direction is exactly
// that of the unit normal (1, 2, 2) / 3.
std::vector<Sample> scaled_normals(float s) {
  const Vec3 n{s, 2 * s, 2 * s};
  return {{{0, 0, 0}, n, 0}, {{0.5f, 0.25f, 0}, n, 1}, {{-0.5f, 0.5f, 0.25f}, n, 0}};
}

TEST_P(ExtremesFullStorage, NormalLengthDoesNotChangeTheResult) {
  // The kernel divides by the largest component before squaring: no overflow at 1e20, no
  // underflow at 1e-20. Each length is compared with the reference on the unit normal.
  const std::vector<Material> mats = {
      material({0.1f, 0.1f, 0.1f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 16.0f, "s16"),
      material({0.1f, 0.1f, 0.1f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 40.5f, "s40.5"),
  };
  const Scene scene = make_scene(
      {2, -1, 4}, mats, {point({1, 2, 3}, {3, 3, 3}, {1, 0, 0.25f}), directional({0.2f, 0.4f, 1})});
  const Expected unit = reference(scene, scaled_normals(1.0f));
  for (float s : {1e-20f, 1e-3f, 1.0f, 1e3f, 1e20f})
    expect_near(scene, shade(scene, scaled_normals(s)), unit,
                "normal of length " + std::to_string(3.0 * s));
}

TEST_P(Extremes, NormalLengthDoesNotChangeTheResultWithinHalfRange) {
  // Half storage holds lengths from about 1e-4 to 65504 per component; 1e-3 and 1e3 are inside.
  const std::vector<Material> mats = {
      material({0.1f, 0.1f, 0.1f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 16.0f, "s16"),
      material({0.1f, 0.1f, 0.1f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 40.5f, "s40.5"),
  };
  const Scene scene = make_scene(
      {2, -1, 4}, mats, {point({1, 2, 3}, {3, 3, 3}, {1, 0, 0.25f}), directional({0.2f, 0.4f, 1})});
  const Expected unit = reference(scene, scaled_normals(1.0f));
  for (float s : {1e-3f, 1e3f})
    expect_near(scene, shade(scene, scaled_normals(s)), unit,
                "normal of length " + std::to_string(3.0 * s));
}

TEST_P(ExtremesFullStorage, DenormalNormalComponents) {
  // The double reference normalises a normal of denormal floats like any other. The float modes
  // build with -cl-denorms-are-zero, so the device may read those components as 0: the
  // documented float-mode result is that of a zero normal (ambient only), whether or not the
  // device actually flushes, and never NaN.
  const std::vector<Material> mats = {
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 0.0f, "s0"),
      material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {1, 1, 1}, 8.0f, "s8"),
  };
  const Scene scene = make_scene(
      {0, 0, 4}, mats,
      {point({1, 0, 1}, {1, 1, 1}, {1, 0, 1}, {0.25f, 0.25f, 0.25f}), directional({0, 0, 1})});
  const std::vector<Sample> cases = {
      {{0, 0, 0}, {1e-40f, 0, 1e-39f}, 0},
      {{0, 0, 0}, {1e-40f, 0, 1e-39f}, 1},
      {{0, 0, 0}, {1e-40f, 0, 0}, 0},
      {{0, 0, 0}, {0, -1e-45f, 0}, 1},
  };
  const auto runs = shade(scene, cases);
  if (float_mode()) {
    expect_all_exact(runs, cases.size(), kDiffuse, kZero, "denormal normal");
    expect_all_exact(runs, cases.size(), kSpecular, kZero, "denormal normal");
    expect_near(scene, runs, reference(scene, cases), "denormal normal", term_bit(kAmbient));
  } else {
    expect_near(scene, runs, reference(scene, cases), "denormal normal");
  }
}

// --- Attenuation ------------------------------------------------------------------------------

TEST_P(LightAtDistance1eMinus30, IsWithinTheBound) {
  // Float squares of 1e-30 underflow, but the direction and the distance are well defined.
  const Material m = material({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, kZero, 0.0f);
  const Vec3 ambient{0.25f, 0.25f, 0.25f};
  for (const Vec3& offset : {Vec3{0, 0, 1e-30f}, Vec3{1e-30f, 0, 1e-30f}}) {
    for (const Vec3& att : {Vec3{1, 0, 0}, Vec3{0, 0, 1}, Vec3{1, 1, 1}}) {
      Light cone = spot(offset, {0, 0, -1}, 60, 2, {1, 1, 1}, ambient);
      cone.attenuation = att;
      for (const Light& l : {point(offset, {1, 1, 1}, att, ambient), cone}) {
        const Scene scene = make_scene({0, 0, 4}, {m}, {l});
        expect_near_reference(scene, {{{0, 0, 0}, {0, 0, 1}}},
                              std::string(to_string(l.type)) + " at distance " +
                                  std::to_string(std::hypot(offset[0], offset[2])) +
                                  ", attenuation (" + std::to_string(att[0]) + ", " +
                                  std::to_string(att[1]) + ", " + std::to_string(att[2]) + ")");
      }
    }
  }
}

TEST_P(LightAtDistance1e20, IsWithinTheBound) {
  // d^2 = 1e40 overflows float; the attenuation is still 1 / (k_c + k_l d + k_q d^2).
  const Material m = material({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, kZero, 0.0f);
  const Vec3 ambient{0.25f, 0.25f, 0.25f};
  for (const Vec3& att : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 1}}) {
    const Light l = point({0, 0, 1e20f}, {1, 1, 1}, att, ambient);
    const Scene scene = make_scene({0, 0, 4}, {m}, {l});
    expect_near_reference(scene, {{{0, 0, 0}, {0, 0, 1}}, {{0.5f, 0, 0}, {0, 0.6f, 0.8f}}},
                          "point light at 1e20, attenuation (" + std::to_string(att[0]) + ", " +
                              std::to_string(att[1]) + ", " + std::to_string(att[2]) + ")");
  }
}

TEST_P(Extremes, LightsFrom1e15To1e19AwayAreWithinTheBound) {
  // d^2 from 4e30 to 1e38: beyond 2^100, where the plain path once handed over to the robust
  // one, and still finite, so the plain path takes them (kernels/model.cl, reach_plain). The
  // attenuations keep the light visible there (k_l d or k_q d^2 of order 1, k_q a normal
  // float: a denormal coefficient is flushed to 0 on the device); a spot cone, and a
  // range window of ten times the distance up to 1e17 (a range whose square is beyond float, as
  // 1e20 is, is not represented: its window is 1), with the Phong and Blinn highlights head-on
  // and off-axis.
  const Material m = material({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, 10.0f);
  const Vec3 ambient{0.25f, 0.25f, 0.25f};
  for (float d : {2e15f, 1e17f, 1e19f}) {
    for (const Vec3& att : {Vec3{1, 0, 0}, Vec3{0, 1 / d, 0}, Vec3{0.5f, 0, 4 / d / d}}) {
      std::vector<std::pair<std::string, Light>> lights = {
          {"point", point({0, 0, d}, {1, 1, 1}, att, ambient)},
          {"spot", spot({0, 0, d}, {0, 0, -1}, 60, 2, {1, 1, 1}, ambient)}};
      lights[1].second.attenuation = att;
      if (d <= 1e17f) {
        Light ranged = point({0, 0, d}, {1, 1, 1}, att, ambient);
        ranged.range = 10 * d;
        lights.push_back({"ranged point", ranged});
      }
      for (const auto& [name, l] : lights)
        for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
          const Scene scene = make_scene({0, 0, 4}, {m}, {l}, model);
          expect_near_reference(scene, {{{0, 0, 0}, {0, 0, 1}}, {{0.5f, 0, 0}, {0, 0.6f, 0.8f}}},
                                name + " at " + std::to_string(d) + ", attenuation (" +
                                    std::to_string(att[0]) + ", " + std::to_string(att[1]) + ", " +
                                    std::to_string(att[2]) + "), " + to_string(model));
        }
    }
  }
}

TEST_P(Extremes, AttenuationWhereTheDenominatorTermsOverflowFloat) {
  // d = 1e19: d^2 = 1e38 is finite but k_q d^2 or k_l d is not; the light is then 1/inf = 0
  // in float, and the double reference's 1e-41 is far below every bound's absolute floor.
  const Material m = material({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, kZero, 0.0f);
  const Vec3 ambient{0.25f, 0.25f, 0.25f};
  for (const Vec3& att : {Vec3{0, 0, 1e3f}, Vec3{1, 0, 1e3f}, Vec3{0, 1e20f, 0}}) {
    const Light l = point({0, 0, 1e19f}, {1, 1, 1}, att, ambient);
    const Scene scene = make_scene({0, 0, 4}, {m}, {l});
    expect_near_reference(scene, {{{0, 0, 0}, {0, 0, 1}}},
                          "point light at 1e19, attenuation (" + std::to_string(att[0]) + ", " +
                              std::to_string(att[1]) + ", " + std::to_string(att[2]) + ")");
  }
}

TEST_P(Extremes, TinyAttenuationDenominators) {
  // att = 1 / max(denominator, FLT_MIN): 1e30 for a denominator of 1e-30, and 2^126 where the
  // denominator is below FLT_MIN, whether the device flushes the denormal denominator or not.
  const Material m = material({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, kZero, 0.0f);
  const Vec3 ambient{0.25f, 0.25f, 0.25f};
  struct Setup {
    Vec3 att;
    float distance;
  };
  for (const Setup& s :
       {Setup{{1e-30f, 0, 0}, 1}, Setup{{0, 0, 1e-30f}, 1}, Setup{{0, 0, 1e-30f}, 1e-5f},
        Setup{{0, 1e-30f, 0}, 1e-10f}, Setup{{1e-38f, 0, 0}, 1}}) {
    const Light l = point({0, 0, s.distance}, {1, 1, 1}, s.att, ambient);
    const Scene scene = make_scene({0, 0, 4}, {m}, {l});
    expect_near_reference(scene, {{{0, 0, 0}, {0, 0, 1}}},
                          "attenuation (" + std::to_string(s.att[0]) + ", " +
                              std::to_string(s.att[1]) + ", " + std::to_string(s.att[2]) +
                              ") at distance " + std::to_string(s.distance));
  }
}

// --- Spot cones -------------------------------------------------------------------------------

TEST_P(Extremes, SpotCutoffZeroGivesNoLightEvenOnTheAxis) {
  // cos(0) = 1 exactly and cs is capped at 1, so "cs > cos(cutoff)" never holds.
  const Material m = material({1, 1, 1}, {1, 1, 1}, {1, 1, 1}, 0.0f);
  const std::vector<Sample> cases = {{{0, 0, 0}, {0, 0, 1}},
                                     {{0, 0, -5}, {0, 0, 1}},
                                     {{1e-3f, 0, 0}, {0, 0, 1}},
                                     {{1, 1, 0}, {0, 0, 1}}};
  for (float exponent : {0.0f, 3.0f, 2.5f}) {
    const Scene scene = make_scene(
        {0, 0, 4}, {m}, {spot({0, 0, 2}, {0, 0, -1}, 0, exponent, {1, 1, 1}, {1, 1, 1})});
    const auto runs = shade(scene, cases);
    expect_all_exact(runs, cases.size(), kRgb, kZero, "cutoff 0");
    expect_all_exact(runs, cases.size(), kAmbient, kZero, "cutoff 0");
  }
}

TEST_P(Extremes, SpotCutoffNinetyLightsTheHalfSpaceButNotItsBoundaryPlane) {
  // cos(90) = 0 exactly; samples in the plane through the light have L.d = 0 exactly in float
  // and double, so the rule "spot = 0 if -L.d <= cos(cutoff)" gives 0 there, for exponent 0 too.
  const Material m = material({1, 1, 1}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, 4.0f);
  const std::vector<Sample> boundary = {{{1, 0, 1}, {-1, 0, 0}},
                                        {{0.5f, -2, 1}, {-0.5f, 2, 0}},
                                        {{3, 4, 1}, {-3, -4, 0.5f}},
                                        {{1, 0, 1.5f}, {-1, 0, -0.5f}}};  // the last one above
  const std::vector<Sample> inside = {
      {{0.5f, 0.25f, 0}, {0, 0, 1}}, {{3, 0, 0.5f}, {0, 0, 1}}, {{0, 0, -2}, {0.6f, 0, 0.8f}}};
  for (float exponent : {0.0f, 2.0f, 2.5f}) {
    const Scene scene = make_scene(
        {0, 0, 4}, {m}, {spot({0, 0, 1}, {0, 0, -1}, 90, exponent, {1, 1, 1}, {1, 1, 1})});
    const std::string what = "cutoff 90, exponent " + std::to_string(exponent);
    const auto runs = shade(scene, boundary);
    expect_all_exact(runs, boundary.size(), kRgb, kZero, what + " on the boundary plane");
    expect_near_reference(scene, inside, what + " inside");
  }
}

TEST_P(Extremes, SpotCutoff180IsAPointLight) {
  // No cone: spot = 1 everywhere, behind the light's direction too, whatever the exponent.
  const Material m = material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, 8.0f);
  std::mt19937 rng(102);
  const SampleBuffer random = test::random_samples(rng, 24, 0);
  std::vector<Sample> cases;
  for (std::size_t i = 0; i < random.size(); ++i)
    cases.push_back(
        {{random.px[i], random.py[i], random.pz[i]}, {random.nx[i], random.ny[i], random.nz[i]}});
  const Light as_point = point({0.5f, 1, 2}, {2, 2, 2}, {1, 0.5f, 0.25f}, {0.25f, 0.25f, 0.25f});
  Light as_spot = spot({0.5f, 1, 2}, {0, 0, 1}, 180, 7.5f, {2, 2, 2}, {0.25f, 0.25f, 0.25f});
  as_spot.attenuation = as_point.attenuation;
  const Scene with_spot = make_scene({0, 0, 4}, {m}, {as_spot});
  const Scene with_point = make_scene({0, 0, 4}, {m}, {as_point});
  const auto spot_runs = shade(with_spot, cases);
  const auto point_runs = shade(with_point, cases);
  // The same device, mode and program: the same arithmetic, so the same bits.
  for (std::size_t r = 0; r < spot_runs.size(); ++r)
    for (int t = 0; t < 4; ++t)
      for (std::size_t k = 0; k < spot_runs[r].out[t].size(); ++k)
        ASSERT_EQ(spot_runs[r].out[t][k], point_runs[r].out[t][k]) << kTermNames[t] << " " << k;
  expect_near(with_spot, spot_runs, reference(with_spot, cases), "cutoff 180");
}

// Samples on the floor under a spot light 4 above the origin pointing down, with 1 - cs spaced
// evenly up to 200 / f, so that cs^f falls from 1 to e^-200; the eye and the light share `up`.
Sweep cone_sweep(double f, const Frame& frame, int steps = 64) {
  Sweep w{frame(0, 0, 4), frame(0, 0, 1), {}};
  for (int k = 0; k <= steps; ++k) {
    const double u = 200.0 / f * k / steps;
    w.cases.push_back({frame(4.0 * std::tan(std::acos(1.0 - u)), 0, 0), frame(0, 0, 1)});
  }
  return w;
}

Scene cone_sweep_scene(const Sweep& w) {
  const Material m = material(kZero, {1, 1, 1}, kZero, 0.0f);
  return make_scene(w.eye, {m}, {spot(w.eye, {-w.up[0], -w.up[1], -w.up[2]}, 20, 1e4f)});
}

TEST_P(Extremes, SpotExponent1e4IsFiniteAndMonotone) {
  for (const Frame& f : sweep_frames()) {
    const Sweep w = cone_sweep(1e4, f);
    const auto runs = shade(cone_sweep_scene(w), w.cases);
    std::size_t failures = 0;
    for (const Shaded& r : runs) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        const float d = r.out[kDiffuse][3 * i];
        const bool ok = std::isfinite(d) && d >= 0.0f && d <= 1.0f &&
                        (i % r.cases == 0 || d <= r.out[kDiffuse][3 * (i - 1)]);
        if (!ok && failures++ < 5)
          ADD_FAILURE() << f.name << ", " << r.label << ": step " << i % r.cases << " gives " << d;
      }
    }
    EXPECT_EQ(failures, 0u);
  }
}

TEST_P(SpotExponent1e4, IsWithinTheBound) {
  for (const Frame& f : sweep_frames()) {
    const Sweep w = cone_sweep(1e4, f);
    const double worst = expect_near_reference(cone_sweep_scene(w), w.cases,
                                               std::string(f.name) + ", spot exponent 1e4");
    std::printf("  %s, spot exponent 1e4: worst error %.3g of the bound (%.3g absolute)\n", f.name,
                worst, last_worst_abs);
  }
}

// --- Overflow ---------------------------------------------------------------------------------

TEST_P(Extremes, LightColoursNearFltMax) {
  const Vec3 overhead{0, 0, 1};
  const std::vector<Sample> cases = {{{0, 0, 0}, {0, 0, 1}}};
  {
    // Large but representable: within the bound like any other value.
    const Material m = material(kZero, {0.5f, 0.25f, 0}, {0.25f, 0.5f, 0}, 0.0f);
    const Scene scene = make_scene({0, 0, 4}, {m}, {directional(overhead, {2e38f, 2e38f, 2e38f})});
    expect_near_reference(scene, cases, "one light of 2e38");
  }
  // Two lights of 3e38: every light sum overflows. The float modes saturate each sum at FLT_MAX
  // before the material multiplies it, so a term is k FLT_MAX (0 for k = 0, not NaN); the
  // beauty, a sum of three terms, may reach +inf. The reference precision sums in double, and
  // its float outputs round those doubles: +inf above FLT_MAX. Half storage stores 65504.
  const Vec3 big{3e38f, 3e38f, 3e38f};
  const Material m = material({1, 0, 0}, {1, 0.5f, 0}, {1, 0.25f, 0}, 0.0f);
  Light a = directional(overhead, big), b = directional(overhead, big);
  a.ambient = big;
  b.ambient = big;
  for (bool clamp : {false, true}) {
    const Scene scene = make_scene({0, 0, 4}, {m}, {a, b}, SpecularModel::Phong, clamp);
    const std::string what = clamp ? "two lights of 3e38, clamped" : "two lights of 3e38";
    const auto runs = shade(scene, cases);
    for (const Shaded& r : runs)
      for (int t = 0; t < 4; ++t)
        for (float v : r.out[t]) ASSERT_FALSE(std::isnan(v)) << what << " " << kTermNames[t];
    const double fm = kFltMax;
    const Vec3 beauty =
        clamp ? Vec3{1, 1, 0} : Vec3{kInf, static_cast<float>(0.5 * fm + 0.25 * fm), 0};
    if (half()) {
      const float h = kHalfMax;
      expect_exact(runs, 0, kAmbient, {h, 0, 0}, what);
      expect_exact(runs, 0, kDiffuse, {h, h, 0}, what);
      expect_exact(runs, 0, kSpecular, {h, h, 0}, what);
      expect_exact(runs, 0, kRgb, clamp ? Vec3{1, 1, 0} : Vec3{h, h, 0}, what);
    } else if (float_mode()) {
      expect_exact(runs, 0, kAmbient, {kFltMax, 0, 0}, what);
      expect_exact(runs, 0, kDiffuse, {kFltMax, 0.5f * kFltMax, 0}, what);
      expect_exact(runs, 0, kSpecular, {kFltMax, 0.25f * kFltMax, 0}, what);
      expect_exact(runs, 0, kRgb, beauty, what);
    } else {
      expect_exact(runs, 0, kAmbient, {kInf, 0, 0}, what);
      expect_exact(runs, 0, kDiffuse, {kInf, static_cast<float>(3e38 * 2 * 0.5), 0}, what);
      expect_exact(runs, 0, kSpecular, {kInf, static_cast<float>(3e38 * 2 * 0.25), 0}, what);
      expect_exact(runs, 0, kRgb, clamp ? Vec3{1, 1, 0} : Vec3{kInf, kInf, 0}, what);
      expect_near(scene, runs, reference(scene, cases), what, term_bit(kRgb));
    }
  }
}

// --- Large world coordinates ------------------------------------------------------------------

TEST_P(Extremes, LargeWorldCoordinatesNeedAnOrigin) {
  // Samples within 0.25 of O = (1e6, 1e6, 1e6), where float spacing is 1/16, under a light one
  // unit away. The exact geometry is O + offset in double; relative to O it is exact in float,
  // so the reference evaluated on the relative scene and offsets is the exact answer.
  const double origin = 1e6;
  const Vec3 world_eye{1e6f + 0.25f, 1e6f - 1.5f, 1e6f + 3.0f};
  const Vec3 world_light{1e6f, 1e6f, 1e6f + 1.0f};
  const Material m = material({0.1f, 0.1f, 0.1f}, {0.8f, 0.6f, 0.4f}, {0.5f, 0.5f, 0.5f}, 16.0f);
  const Light world_l = point(world_light, {1, 1, 1}, {0, 0, 1});
  const Scene world = make_scene(world_eye, {m}, {world_l});
  const Scene relative =
      make_scene({0.25f, -1.5f, 3.0f}, {m}, {point({0, 0, 1}, {1, 1, 1}, {0, 0, 1})});
  std::mt19937 rng(103);
  std::uniform_real_distribution<float> u(-0.25f, 0.25f);
  std::normal_distribution<float> g;
  std::vector<Sample> offsets, world_float;
  for (int i = 0; i < 64; ++i) {
    Sample s;
    s.p = {u(rng), u(rng), u(rng)};
    s.n = {g(rng), g(rng), g(rng) + 2.5f};
    offsets.push_back(s);
    Sample w = s;
    for (int k = 0; k < 3; ++k) w.p[k] = static_cast<float>(origin + s.p[k]);
    world_float.push_back(w);
  }
  const Expected exact = reference(relative, offsets);

  // (b) Offsets with OriginMode::Given: the library rebases the scene in double.
  ShadeOptions given = options();
  given.origin_mode = OriginMode::Given;
  given.origin = {origin, origin, origin};
  const double err_given =
      expect_near(relative, shade(world, offsets, given), exact, "offsets, origin given");
  const double abs_given = last_worst_abs;

  // OriginMode::Auto on float world positions: it cannot restore what rounding the positions to
  // float lost, but evaluates the geometry those floats describe with relative arithmetic. That
  // geometry, relative to O, is exact in float (multiples of 1/16 near 0).
  std::vector<Sample> world_relative = world_float;
  for (Sample& s : world_relative)
    for (int k = 0; k < 3; ++k) s.p[k] = static_cast<float>(static_cast<double>(s.p[k]) - origin);
  ShadeOptions automatic = options();
  automatic.origin_mode = OriginMode::Auto;
  const double err_auto = expect_near(relative, shade(world, world_float, automatic),
                                      reference(relative, world_relative), "world floats, auto");
  const double abs_auto = last_worst_abs;

  std::printf("  offsets with the origin given: worst error %.3g (%.3g of the bound)\n", abs_given,
              err_given);
  std::printf(
      "  world floats with the origin automatic: worst error %.3g (%.3g of the bound), "
      "against the float positions' own geometry\n",
      abs_auto, err_auto);
  if (half()) return;  // world coordinates beyond 65504 are not half storage's range

  // (a) Float world coordinates as they are: the inputs themselves are 1/32 off.
  const auto none = shade(world, world_float);
  double worst = 0, worst_abs = 0;
  const double p = largest_exponent(relative);
  for (const Shaded& r : none) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = i % r.cases;
        const double w = exact.term[kRgb][3 * k + c];
        const double e = std::abs(r.get(kRgb, i, c) - w);
        worst = std::max(worst, e / bound(w, exact.magnitude[3 * k + c], p));
        worst_abs = std::max(worst_abs, e);
      }
    }
  }
  std::printf("  world floats without an origin: worst error %.3g (%.3g of the bound)\n", worst_abs,
              worst);
  EXPECT_GT(worst, 1.0) << "rounding world positions to float should cost more than the bound";
  // Where that error comes from: against the geometry the float positions describe, the same
  // run is measured (not asserted: here the light and eye are within a factor 2 of the samples'
  // coordinates, so float subtraction happens to be exact, which nothing guarantees in general).
  const Expected own = reference(relative, world_relative);
  double worst_own = 0;
  for (const Shaded& r : none)
    for (std::size_t i = 0; i < r.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = i % r.cases;
        const double w = own.term[kRgb][3 * k + c];
        worst_own = std::max(
            worst_own, std::abs(r.get(kRgb, i, c) - w) / bound(w, own.magnitude[3 * k + c], p));
      }
  std::printf(
      "  world floats without an origin, against the float positions' own geometry: "
      "worst error %.3g of the bound\n",
      worst_own);
}

// --- Non-finite inputs ------------------------------------------------------------------------

class NonFiniteInputs : public ExtremesBase {
 protected:
  void SetUp() override {
    std::mt19937 rng(104);
    scene_ = std::make_unique<Scene>(test::random_scene(rng, {1, 1, 1}));
    samples_ = test::random_samples(rng, 48, 0);
    samples_.px[5] = kNaN;
    samples_.nz[17] = kInf;
    samples_.py[30] = -kInf;
    samples_.nx[30] = kNaN;
    // Background: never looked at, so neither rejected nor counted.
    samples_.mask.assign(48, 1);
    samples_.mask[33] = 0;
    samples_.pz[33] = kNaN;
    for (auto& v : out_) v.assign(3 * 48, -7.0f);
  }
  ShadeStats run(const ShadeOptions& o) {
    Outputs out;
    out.rgb = out_[0];
    out.ambient = out_[1];
    out.diffuse = out_[2];
    out.specular = out_[3];
    return Shader(context()).shade(*scene_, samples_.view(), out, o);
  }
  std::unique_ptr<Scene> scene_;
  SampleBuffer samples_;
  std::vector<float> out_[4];
};

TEST_P(NonFiniteInputs, AreRejectedWithTheCountAndTheFirstIndexByDefault) {
  try {
    run(options());
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "3 samples have non-finite positions or normals; the first is sample 5"),
              std::string::npos)
        << e.what();
  }
  for (const auto& v : out_)
    for (float f : v) ASSERT_EQ(f, -7.0f) << "output written despite the error";
}

TEST_P(NonFiniteInputs, ShadeAsZeroGivesZeroAndCountsThem) {
  ShadeOptions o = options();
  o.nonfinite = NonFinitePolicy::ShadeAsZero;
  const ShadeStats stats = run(o);
  EXPECT_EQ(stats.nonfinite_samples, 3u);
  for (std::size_t i : {5u, 17u, 30u, 33u})
    for (const auto& v : out_)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(v[3 * i + c], 0.0f) << "sample " << i;
  // The other samples are shaded as usual.
  SampleBuffer finite = samples_;
  for (std::size_t i : {5u, 17u, 30u, 33u}) {
    finite.px[i] = finite.py[i] = finite.pz[i] = 0;
    finite.nx[i] = finite.ny[i] = finite.nz[i] = 1;
  }
  if (half())
    for (auto* v : {&finite.px, &finite.py, &finite.pz, &finite.nx, &finite.ny, &finite.nz})
      for (float& f : *v) f = through_half(f);
  std::vector<double> ref(3 * 48);
  shade_reference(*scene_, finite.view(), ref.data());
  const std::vector<double> mag = test::term_magnitude(*scene_, finite);
  const double p = largest_exponent(*scene_);
  for (std::size_t i = 0; i < 48; ++i) {
    if (i == 5 || i == 17 || i == 30 || i == 33) continue;
    if (test::discontinuity_margin(*scene_, finite, i) < 1e-5) continue;
    for (int c = 0; c < 3; ++c) {
      const double w = ref[3 * i + c];
      EXPECT_NEAR(out_[0][3 * i + c], w, std::max(bound(w, mag[3 * i + c], p), 1e-7 * std::abs(w)))
          << "sample " << i;
    }
  }
}

TEST_P(NonFiniteInputs, MaskedOutNaNSamplesAreNeverRejected) {
  samples_.px[5] = samples_.nz[17] = samples_.py[30] = samples_.nx[30] = 0.5f;
  const ShadeStats stats = run(options());  // the default policy: Reject
  EXPECT_EQ(stats.nonfinite_samples, 0u);
  for (const auto& v : out_)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(v[3 * 33 + c], 0.0f);
}

// --- Specular exponents below 1 ---------------------------------------------------------------

TEST_P(Extremes, ShininessBelowOneNearRDotEZeroMeetsOnlyAWeakerBound) {
  // x^p with p < 1 has an unbounded derivative at x = 0. Where R.e is near 0 it comes out of a
  // cancellation (2 (n.L)(n.e) - L.e of terms near 1/2), with an absolute error of a few ulp of
  // 1; x^p turns that into up to (few ulp)^p, far above a relative bound. The test holds the
  // kernel to mode bound + k_s c delta^p, delta = 2^-20 in float (16 ulp of 1) and 2^-49 in
  // double, and prints the worst error against the plain mode bound.
  const double n_dir[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3};
  const double l_dir[3] = {0.0, 0.6, 0.8};
  const Vec3 n{1.0f / 3, 2.0f / 3, 2.0f / 3};
  double nl = 0;
  for (int k = 0; k < 3; ++k) nl += n_dir[k] * l_dir[k];
  double r[3], t[3], tt = 0, rt = 0;
  for (int k = 0; k < 3; ++k) r[k] = 2 * nl * n_dir[k] - l_dir[k];
  // t: a unit vector perpendicular to R (and not along n), so e = cos(a) t + sin(a) R has
  // R.e = sin(a).
  const double helper[3] = {1, 0, 0};
  for (int k = 0; k < 3; ++k) rt += helper[k] * r[k];
  for (int k = 0; k < 3; ++k) {
    t[k] = helper[k] - rt * r[k];
    tt += t[k] * t[k];
  }
  std::vector<Sample> cases;
  std::vector<Vec3> eyes;
  for (int i = 0; i <= 40; ++i) {
    const double a = -1e-6 + 1e-3 * std::pow(i / 40.0, 3);
    Vec3 eye;
    for (int k = 0; k < 3; ++k)
      eye[k] = static_cast<float>(4.0 * (std::cos(a) * t[k] / std::sqrt(tt) + std::sin(a) * r[k]));
    eyes.push_back(eye);
  }
  const double delta = float_mode() ? std::ldexp(1.0, -20) : std::ldexp(1.0, -49);
  for (float p : {0.25f, 0.5f, 0.75f}) {
    double worst_plain = 0, worst_abs = 0;
    std::size_t failures = 0;
    const Material m = material(kZero, kZero, {1, 1, 1}, p);
    for (const Vec3& eye : eyes) {
      const Scene scene = make_scene(eye, {m}, {directional({0, 0.6f, 0.8f})});
      const std::vector<Sample> at = {{{0, 0, 0}, n}};
      const auto runs = shade(scene, at);
      const Expected want = reference(scene, at);
      for (const Shaded& run : runs) {
        for (std::size_t i = 0; i < run.size(); ++i) {
          const double w = want.term[kSpecular][0];
          const double err = std::abs(run.out[kSpecular][3 * i] - w);
          const double plain = bound(w, want.magnitude[0], p);
          worst_plain = std::max(worst_plain, err / plain);
          worst_abs = std::max(worst_abs, err);
          // 1e-7 w: the reference precision's float output is its double rounded once.
          if (!(err <= plain + std::pow(delta, p) + 1e-7 * w) && failures++ < 5)
            ADD_FAILURE() << "p = " << p << ": " << run.out[kSpecular][3 * i] << " vs " << w;
        }
      }
    }
    EXPECT_EQ(failures, 0u);
    std::printf(
        "  shininess %g near R.e = 0: worst error %.3g (%.3g of the plain bound, weaker "
        "bound adds %.3g)\n",
        p, worst_abs, worst_plain, std::pow(delta, p));
  }
}

INSTANTIATE_TEST_SUITE_P(AllModes, Extremes, testing::ValuesIn(all_modes(true)), mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, ExtremesFullStorage, testing::ValuesIn(all_modes(false)),
                         mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, NonFiniteInputs, testing::ValuesIn(all_modes(true)), mode_name);

// Suites of cases at the edges of the bounds (exponents to 1e6, lights 1e-30 and 1e20 away),
// kept apart so that a device that misses one shows it under the case's own name.
INSTANTIATE_TEST_SUITE_P(AllModes, BlinnHighShininessUpTo1e4, testing::ValuesIn(all_modes(true)),
                         mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, HighShininess1e5To1e6, testing::ValuesIn(all_modes(true)),
                         mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, SpotExponent1e4, testing::ValuesIn(all_modes(true)), mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, LightAtDistance1eMinus30, testing::ValuesIn(all_modes(true)),
                         mode_name);
INSTANTIATE_TEST_SUITE_P(AllModes, LightAtDistance1e20, testing::ValuesIn(all_modes(true)),
                         mode_name);

// --- Build options: flushing denormals, contraction and mad -----------------------------------

// The options of a program in the context's table, read back from its key.
std::string options_of_key(const std::string& key) {
  const std::string tag = "options: ";
  const std::size_t at = key.find(tag);
  if (at == std::string::npos) return {};
  const std::size_t end = key.find('\n', at);
  return key.substr(at + tag.size(), end == std::string::npos ? end : end - at - tag.size());
}

// The line `tag: value` of a program key.
std::string key_field(const std::string& key, const std::string& tag) {
  const std::size_t at = key.find(tag + ": ");
  if (at == std::string::npos) return {};
  const std::size_t begin = at + tag.size() + 2, end = key.find('\n', begin);
  return key.substr(begin, end == std::string::npos ? end : end - begin);
}

// The keys of the programs the library uses for `scene` and `o` that `ctx` did not hold before
// this call, by entry file ("shade.cl", "shade_general.cl", ...).
std::map<std::string, std::string> new_program_keys(Context& ctx, const Scene& scene,
                                                    const ShadeOptions& o) {
  std::set<std::string> before;
  for (const auto& kv : context_impl(ctx).programs) before.insert(kv.first);
  Shader(ctx).prepare(scene, o);
  std::map<std::string, std::string> keys;
  for (const auto& kv : context_impl(ctx).programs)
    if (!before.count(kv.first)) keys[key_field(kv.first, "entry")] = kv.first;
  return keys;
}

// The key of the scene's (plain) program, or "" when `ctx` had built it before this call.
std::string new_program_key(Context& ctx, const Scene& scene, const ShadeOptions& o) {
  const auto keys = new_program_keys(ctx, scene, o);
  const auto it = keys.find("shade.cl");
  return it == keys.end() ? std::string() : it->second;
}

// Puts `program` in the entry of `key`, as if the library had built it: its kernel and
// first-launch record belong to the program they came from.
void swap_program(std::map<std::string, ProgramEntry>& programs, const std::string& key,
                  const cl::Program& program) {
  ProgramEntry& entry = programs.at(key);
  entry.program = program;
  entry.kernel.reset();
  entry.launched = false;
}

bool has_flag(const std::string& options, const std::string& flag) {
  return (" " + options + " ").find(" " + flag + " ") != std::string::npos;
}

Scene small_scene() {
  return make_scene({0, 0, 4}, {material({0.1f, 0.1f, 0.1f}, {1, 1, 1}, {1, 1, 1}, 8.0f)},
                    {point({1, 1, 1}, {1, 1, 1}, {1, 0, 1})});
}

TEST(ExtremesBuildOptions, FloatModesFlushDenormalsAndOnlyFastEnablesMad) {
  struct Want {
    Precision precision;
    bool half, denorms_are_zero, mad;
  };
  for (bool specialise : {true, false}) {
    for (const Want& w :
         {Want{Precision::Reference, false, false, false},
          Want{Precision::Precise, false, true, false}, Want{Precision::Precise, true, true, false},
          Want{Precision::Fast, false, true, true}, Want{Precision::Fast, true, true, true}}) {
      Context ctx;  // a table of its own, so the new program is the only one
      ShadeOptions o;
      o.precision = w.precision;
      o.half_storage = w.half;
      o.specialise = specialise ? Specialise::Always : Specialise::Never;
      const std::string key = new_program_key(ctx, small_scene(), o);
      const std::string opts = options_of_key(key);
      ASSERT_FALSE(opts.empty()) << "no options in the program key:\n" << key;
      EXPECT_EQ(has_flag(opts, "-cl-denorms-are-zero"), w.denorms_are_zero) << opts;
      EXPECT_EQ(has_flag(opts, "-cl-mad-enable"), w.mad) << opts;
      // Nothing that would let the compiler assume away NaN, infinities or signed zeros.
      for (const char* f : {"-cl-fast-relaxed-math", "-cl-finite-math-only",
                            "-cl-unsafe-math-optimizations", "-cl-no-signed-zeros"})
        EXPECT_FALSE(has_flag(opts, f)) << opts;
      if (!specialise)
        std::printf("  %s%s: %s\n", to_string(w.precision), w.half ? " + half" : "", opts.c_str());
    }
  }
}

// The library's programs for a precision rebuilt with multiply-adds fused and unfused, swapped
// into the program table and run through Shader::shade: the results must stay within the mode's
// bound either way. Bit equality between the variants (or across devices or modes) is not part
// of the contract; the test prints how many outputs differ.
class FusedMultiplyAdd : public testing::TestWithParam<Precision> {};

TEST_P(FusedMultiplyAdd, OnOrOffResultsStayWithinTheBound) {
  const Precision precision = GetParam();
  Context ctx;
  auto& programs = context_impl(ctx).programs;
  std::mt19937 rng(105);
  std::vector<Scene> scenes;
  std::vector<SampleBuffer> samples;
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    scenes.push_back(test::random_scene(rng, {2, 3, 3, model, false, 3}));
    samples.push_back(test::random_samples(rng, 1003, 3));
  }
  const std::string mad = " -cl-mad-enable";
  // The shading kernels a call runs, by entry: the plain one (the scene's, or the generic one)
  // and the general one (always generic, so built once: later scenes find it in the table);
  // both are rebuilt for each variant.
  std::map<std::string, std::string> keys;
  for (bool specialise : {true, false}) {
    for (std::size_t s = 0; s < scenes.size(); ++s) {
      ShadeOptions o;
      o.precision = precision;
      o.specialise = specialise ? Specialise::Always : Specialise::Never;
      for (const auto& kv : new_program_keys(ctx, scenes[s], o)) keys[kv.first] = kv.second;
      ASSERT_TRUE(keys.count("shade.cl") && keys.count("shade_general.cl")) << "programs not found";
      std::map<std::string, cl::Program> original;
      for (const char* entry : {"shade.cl", "shade_general.cl"})
        original[entry] = programs.at(keys[entry]).program;
      const std::string built = options_of_key(keys["shade.cl"]);
      ASSERT_FALSE(built.empty()) << keys["shade.cl"];
      const bool has_mad = has_flag(built, "-cl-mad-enable");
      struct Variant {
        std::string name;
        bool rebuild, mad, contract_off;
      };
      const Variant variants[] = {
          {"as the library builds it", false, has_mad, false},
          {has_mad ? "without -cl-mad-enable" : "with -cl-mad-enable", true, !has_mad, false},
          {"with FP_CONTRACT OFF and no -cl-mad-enable", true, false, true},
      };
      std::vector<float> first;
      for (const Variant& v : variants) {
        if (v.rebuild) {
          for (const char* entry : {"shade.cl", "shade_general.cl"}) {
            std::string options = options_of_key(keys[entry]);
            if (const std::size_t at = options.find(mad); at != std::string::npos)
              options.erase(at, mad.size());
            if (v.mad) options += mad;
            const std::string source =
                (v.contract_off ? "#pragma OPENCL FP_CONTRACT OFF\n" : "") + kernel_source(entry);
            cl::Program program(context_impl(ctx).context, source);
            try {
              program.build(std::vector<cl::Device>{context_impl(ctx).device}, options.c_str());
            } catch (const cl::Error&) {
              FAIL() << v.name << ": build of " << entry << " failed\n"
                     << program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(context_impl(ctx).device);
            }
            swap_program(programs, keys[entry], program);
          }
        }
        const std::size_t n = samples[s].size();
        std::vector<double> ref(3 * n);
        shade_reference(scenes[s], samples[s].view(), ref.data());
        const std::vector<double> mag = test::term_magnitude(scenes[s], samples[s]);
        const double p = largest_exponent(scenes[s]);
        std::size_t differing = 0, failures = 0;
        // The shape the programs were built for (the default on this device).
        const KernelShape shape =
            context_impl(ctx).info.is_gpu ? KernelShape::Scalar : KernelShape::Vector;
        std::vector<float> rgb(3 * n);
        std::vector<double> rgb_double(precision == Precision::Reference ? 3 * n : 0);
        Outputs out;
        out.rgb = rgb;
        out.rgb_double = rgb_double;
        ShadeOptions so = o;
        so.shape = shape;
        Shader(ctx).shade(scenes[s], samples[s].view(), out, so);
        for (std::size_t i = 0; i < n; ++i) {
          if (test::discontinuity_margin(scenes[s], samples[s], i) < 1e-5) continue;
          for (int c = 0; c < 3; ++c) {
            const std::size_t k = 3 * i + c;
            const double got = rgb_double.empty() ? rgb[k] : rgb_double[k];
            const double a = std::abs(ref[k]);
            // The mode's bound (ExtremesBase::bound without half storage).
            const double tol =
                precision == Precision::Reference ? 1e-12 * mag[k] + 1e-300
                : precision == Precision::Precise
                    ? 64.0 * std::ldexp(1.0, -23) * (1.0 + p) * a + std::ldexp(1.0, -24)
                    : (a <= 1.0 ? 1.0 / 1024.0 : 1e-3 * a);
            if (!(std::abs(got - ref[k]) <= tol) && failures++ < 5)
              ADD_FAILURE() << v.name << ", " << to_string(shape) << ": sample " << i << " channel "
                            << c << ": " << got << " vs " << ref[k] << ", bound " << tol;
          }
        }
        if (first.empty()) {
          first = rgb;
        } else {
          for (std::size_t k = 0; k < rgb.size(); ++k) differing += rgb[k] != first[k];
        }
        EXPECT_EQ(failures, 0u) << v.name;
        std::printf(
            "  %s, %s kernel, %s: %zu of %zu outputs differ in their bits from the "
            "library's build\n",
            to_string(precision), specialise ? "specialised" : "generic", v.name.c_str(), differing,
            3 * n);
      }
      for (const auto& kv : original) swap_program(programs, keys[kv.first], kv.second);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllPrecisions, FusedMultiplyAdd,
                         testing::Values(Precision::Reference, Precision::Precise, Precision::Fast),
                         [](const testing::TestParamInfo<Precision>& info) {
                           return std::string(to_string(info.param));
                         });

}  // namespace
}  // namespace clshade
