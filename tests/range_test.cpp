// The light range window w(d) = clamp(1 - (d / range)^4, 0, 1)^2 in the scalar reference,
// against closed forms worked out by hand: exactly 0 at and beyond the range, continuous there
// with zero slope, decreasing in d, scale-free, and exactly 1 where d / range is negligible.
//
// Most tests put a light straight above a sample at the origin with normal +z and attenuation
// (1, 0, 0) and read the ambient and diffuse outputs: L = (0, 0, 1) exactly, so n.L = 1, att = 1
// and a white material make both equal the window itself, with no other rounding on the way.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "clshade/reference.hpp"
#include "clshade/scene.hpp"

namespace clshade {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr float kDenormMin = std::numeric_limits<float>::denorm_min();

Material white() {
  Material m;
  m.name = "white";
  m.ambient = {1.0f, 1.0f, 1.0f};
  m.diffuse = {1.0f, 1.0f, 1.0f};
  m.specular = {0.0f, 0.0f, 0.0f};
  m.shininess = 1.0f;
  return m;
}

// A material with every term, so that "exactly 0" is tested on the specular output as well.
Material glossy() {
  Material m;
  m.name = "glossy";
  m.ambient = {0.5f, 0.25f, 0.75f};
  m.diffuse = {0.5f, 0.25f, 0.125f};
  m.specular = {0.25f, 0.75f, 0.5f};
  m.shininess = 8.0f;
  return m;
}

// A point light, or a spot light aiming down -z (on its axis the spot factor is exactly 1).
Light light_at(LightType type, Vec3 position, float range, Vec3 attenuation = {1.0f, 0.0f, 0.0f}) {
  Light l;
  l.type = type;
  l.position = position;
  l.direction = {0.0f, 0.0f, -1.0f};
  if (type == LightType::Spot) {
    l.cutoff = 30.0f;
    l.exponent = 4.0f;
  }
  l.color = {1.0f, 1.0f, 1.0f};
  l.ambient = {1.0f, 1.0f, 1.0f};
  l.attenuation = attenuation;
  l.range = range;
  return l;
}

Scene scene_of(std::vector<Light> lights, Material m = white()) {
  SceneDesc d;
  d.eye = {0.0f, 0.0f, 10.0f};
  d.materials = {std::move(m)};
  d.lights = std::move(lights);
  return Scene(d);
}

ReferenceSample shade_below(const Light& light, Material m = white()) {
  return shade_reference_sample(scene_of({light}, std::move(m)), {0, 0, 0}, {0, 0, 1}, 0);
}

// The window of a light `d` above the sample, read from the ambient output (see the top).
double window(LightType type, float d, float range) {
  const ReferenceSample s = shade_below(light_at(type, {0.0f, 0.0f, d}, range));
  EXPECT_EQ(s.ambient[0], s.diffuse[0]) << "d " << d << " range " << range;
  return s.ambient[0];
}

// Bitwise equality of every output, for "the same result exactly".
void expect_same(const ReferenceSample& a, const ReferenceSample& b, const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(a.ambient[c], b.ambient[c]) << what << " ambient " << c;
    EXPECT_EQ(a.diffuse[c], b.diffuse[c]) << what << " diffuse " << c;
    EXPECT_EQ(a.specular[c], b.specular[c]) << what << " specular " << c;
    EXPECT_EQ(a.rgb[c], b.rgb[c]) << what << " rgb " << c;
  }
}

void expect_all_zero(const ReferenceSample& s, const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(s.ambient[c], 0.0) << what << " ambient " << c;
    EXPECT_EQ(s.diffuse[c], 0.0) << what << " diffuse " << c;
    EXPECT_EQ(s.specular[c], 0.0) << what << " specular " << c;
    EXPECT_EQ(s.rgb[c], 0.0) << what << " rgb " << c;
  }
}

const LightType kPositional[] = {LightType::Point, LightType::Spot};

std::string name(LightType type) { return to_string(type); }

TEST(RangeWindow, ALightAtOrBeyondItsRangeContributesExactlyNothing) {
  // Exactly 0, not merely small: a light culled there must give the same result as one shaded.
  // The attenuation and the glossy material make every term non-zero without the range, so the
  // zeros below come from the window alone, the light's ambient term included.
  struct Case {
    float range;
    float d;
  };
  const Case cases[] = {
      {1.0f, 1.0f},          {1.0f, std::nextafter(1.0f, 2.0f)},
      {1.0f, 2.0f},          {1.0f, 1e30f},
      {3.0f, 3.0f},          {3.0f, 1e6f},
      {1e-30f, 1e-30f},      {1e-30f, 1.0f},
      {1e30f, 1e30f},        {1e30f, FLT_MAX},
      {FLT_MAX, FLT_MAX},    {kDenormMin, kDenormMin},
      {kDenormMin, FLT_MAX},
  };
  for (LightType type : kPositional) {
    for (const Case& c : cases) {
      const std::string what =
          name(type) + " range " + std::to_string(c.range) + " at d " + std::to_string(c.d);
      const ReferenceSample without =
          shade_below(light_at(type, {0, 0, c.d}, 0.0f, {1.0f, 0.5f, 0.25f}), glossy());
      ASSERT_GT(without.ambient[0], 0.0) << what << ": the test needs a lit sample";
      expect_all_zero(
          shade_below(light_at(type, {0, 0, c.d}, c.range, {1.0f, 0.5f, 0.25f}), glossy()), what);
    }
  }
}

TEST(RangeWindow, ALightBeyondItsRangeLeavesTheOtherLightsResultUnchanged) {
  // What exact culling needs: dropping the light gives bit for bit the same sum, because adding
  // an exact 0 changes nothing.
  Light other;
  other.type = LightType::Directional;
  other.direction = {0.0f, -1.0f, -1.0f};
  other.ambient = {0.125f, 0.25f, 0.5f};
  for (LightType type : kPositional) {
    const Light culled = light_at(type, {0.25f, -0.5f, 4.0f}, 4.0f, {1.0f, 0.5f, 0.25f});
    const DVec3 v{0.25, 0.5, 0.125};
    const DVec3 n{0.0, 0.6, 0.8};
    expect_same(shade_reference_sample(scene_of({other, culled}, glossy()), v, n, 0),
                shade_reference_sample(scene_of({other}, glossy()), v, n, 0), name(type));
    expect_same(shade_reference_sample(scene_of({culled, other}, glossy()), v, n, 0),
                shade_reference_sample(scene_of({other}, glossy()), v, n, 0),
                name(type) + " first");
  }
}

TEST(RangeWindow, HalfTheRangeGivesTheClosedFormExactly) {
  // w(range / 2) = (1 - 1/16)^2 = 225/256. At q = 1/2 every step is exact in binary (q, 1 - q,
  // 1 + q, 1 + q^2 and their products have few bits), and d / range is exactly 1/2 for any float
  // range, so equality is exact whatever the scale, subnormal and FLT_MAX included.
  const double expected = (1.0 - 1.0 / 16.0) * (1.0 - 1.0 / 16.0);
  ASSERT_EQ(expected, 225.0 / 256.0);
  for (LightType type : kPositional) {
    for (float range : {1.0f, 3.0f, 0.1f, 1e-30f, 1e30f, FLT_MAX, 2 * kDenormMin}) {
      EXPECT_EQ(window(type, range / 2, range), expected) << name(type) << " range " << range;
    }
  }
}

TEST(RangeWindow, MultipliesTheAttenuation) {
  // Inverse square at d = 1.5 with range 3: att = 1 / 2.25 times 225/256. Two roundings on each
  // side (the reciprocal and one product), so within 2 ulp.
  for (LightType type : kPositional) {
    const ReferenceSample s = shade_below(light_at(type, {0, 0, 1.5f}, 3.0f, {0, 0, 1}));
    const double expected = 225.0 / 256.0 / 2.25;
    EXPECT_NEAR(s.diffuse[0], expected, 2 * kEps * expected) << name(type);
    EXPECT_NEAR(s.ambient[0], expected, 2 * kEps * expected) << name(type);
  }
}

TEST(RangeWindow, MatchesThePolynomialInsideTheRange) {
  // The test's own form of the window, (1 - q^4)^2 expanded as 1 - 2 q^4 + q^8, is a different
  // evaluation from the reference's. The expanded sum cancels as q nears 1, so its error is
  // relative to the magnitude of its terms, 1 + 2 q^4 + q^8, not to the value: 8 ulp of that
  // magnitude covers both chains of roundings (five or six each).
  for (LightType type : kPositional) {
    for (float range : {1.0f, 7.0f, 1e-20f, 1e20f}) {
      for (double q : {0.001, 0.01, 0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 0.9, 0.95, 0.999}) {
        const float d = static_cast<float>(q * range);
        const double qq = static_cast<double>(d) / range;
        const double q4 = qq * qq * qq * qq;
        const double expected = 1.0 - 2.0 * q4 + q4 * q4;
        EXPECT_NEAR(window(type, d, range), expected, 8 * kEps * (1.0 + 2.0 * q4 + q4 * q4))
            << name(type) << " range " << range << " q " << qq;
      }
    }
  }
}

TEST(RangeWindow, IsOneOnlyAtTheLightAndOneWhereTheQuotientIsNegligible) {
  // d = 0: the light exactly at the sample has window 1 (att = 1 with k_c = 1, ambient only).
  // q^4 below half an ulp of 1 (q below about 8.6e-5): exactly 1 in double, hence equal to no
  // range. At q = 1e-3 (q^4 = 1e-12) it is already below 1.
  for (LightType type : kPositional) {
    const ReferenceSample at = shade_below(light_at(type, {0, 0, 0}, 1.0f));
    EXPECT_EQ(at.ambient[0], type == LightType::Spot ? 0.0 : 1.0) << name(type);
    EXPECT_EQ(window(type, 1e-30f, 1.0f), 1.0) << name(type);
    EXPECT_EQ(window(type, 1e-5f, 1.0f), 1.0) << name(type);
    EXPECT_EQ(window(type, 1.0f, 1e30f), 1.0) << name(type);
    EXPECT_EQ(window(type, 1e-20f, FLT_MAX), 1.0) << name(type);
    EXPECT_LT(window(type, 0.001f, 1.0f), 1.0) << name(type);  // 1 - 2e-12
  }
  // A spot light at the sample is outside its own cone (cs = 0), so only the point light above
  // checks the d = 0 window; with no cone the spot is the point light and has window 1 too.
  Light no_cone = light_at(LightType::Spot, {0, 0, 0}, 1.0f);
  no_cone.cutoff = 180.0f;
  EXPECT_EQ(shade_below(no_cone).ambient[0], 1.0);
  // With inverse-square attenuation the light at the sample keeps att = 1 / FLT_MIN, unchanged
  // by its range.
  for (float range : {1.0f, kDenormMin}) {
    expect_same(shade_below(light_at(LightType::Point, {0, 0, 0}, range, {0, 0, 1})),
                shade_below(light_at(LightType::Point, {0, 0, 0}, 0.0f, {0, 0, 1})),
                "at the sample, range " + std::to_string(range));
  }
}

TEST(RangeWindow, ContinuousAtTheRangeWithZeroSlope) {
  // Near the range, with h = range - d and e = h / range, 1 - q^4 = e (2 - e) (2 - 2e + e^2), so
  //   w = 16 e^2 ((1 - e/2) (1 - e + e^2/2))^2,
  // and w / (16 e^2) lies in [1 - 3e, 1]: w -> 0 like 16 h^2 / range^2, the Taylor term that a
  // zero first derivative and w'' = 32 / range^2 at the range predict. The window is C1 there.
  // The extra 64 ulp in the bound cover the reference's rounding of a value that is not 0.
  for (LightType type : kPositional) {
    for (float range : {1.0f, 3.0f, 1e-10f, 5e12f}) {
      double previous = 1.0;
      for (int k = 4; k <= 22; ++k) {
        const float d = range - std::ldexp(range, -k);
        const double h = static_cast<double>(range) - d;  // exact: d is within a factor 2
        const double e = h / range;
        const double w = window(type, d, range);
        const std::string what =
            name(type) + " range " + std::to_string(range) + " e 2^-" + std::to_string(k);
        ASSERT_GT(w, 0.0) << what;  // strictly inside: not cut early
        const double ratio = w / (16 * e * e);
        EXPECT_LE(ratio, 1.0 + 64 * kEps) << what;
        EXPECT_GE(ratio, 1.0 - 3 * e - 64 * kEps) << what;
        EXPECT_LT(w, previous) << what;
        previous = w;
      }
      // The largest float below the range: positive and next to nothing (e <= 2^-23, a float's
      // spacing relative to its value, so w <= 16 * 2^-46); the range itself: 0.
      const double w_below = window(type, std::nextafter(range, 0.0f), range);
      EXPECT_GT(w_below, 0.0) << name(type) << " range " << range;
      EXPECT_LE(w_below, 16 * std::ldexp(1.0, -46)) << name(type) << " range " << range;
      EXPECT_EQ(window(type, range, range), 0.0) << name(type) << " range " << range;
    }
  }
}

TEST(RangeWindow, SlopeInsideTheRangeIsTheDerivative) {
  // w'(d) = -8 q^3 (1 - q^4) / range. A central difference with step h differs from it by at
  // most h^2 max|w'''| / 6 = 48 h^2 / range^3 (|d^3 w / dq^3| <= 288 on [0, 1]), plus the
  // reference's rounding of the two values (a few ulp of 1) divided by 2h: 1e-12 at h = 2^-10.
  const double h = std::ldexp(1.0, -10);  // range 1: d +- h is exact in float for these d
  for (LightType type : kPositional) {
    for (float d : {0.25f, 0.5f, 0.75f, 0.8f, 0.9f, 0.99f}) {
      const double q = d;
      const double slope = (window(type, static_cast<float>(d + h), 1.0f) -
                            window(type, static_cast<float>(d - h), 1.0f)) /
                           (2 * h);
      const double derivative = -8 * q * q * q * (1 - q * q * q * q);
      EXPECT_NEAR(slope, derivative, 48 * h * h + 1e-12) << name(type) << " d " << d;
    }
  }
}

TEST(RangeWindow, LightDecreasesStrictlyWithDistanceUntilTheRange) {
  // With any attenuation the window makes the light fall off faster, never slower. The steps
  // (range / 1000) are coarse: the smallest drop between neighbours, near d = 0 with
  // attenuation (1, 0, 0), is 2 q^4 ~ 2e-12 of the value, far above double rounding, so the
  // decrease is strict with no tolerance. From the range on the light is exactly 0.
  const float range = 5.0f;
  const Vec3 attenuations[] = {{1, 0, 0}, {1, 0.5f, 0.25f}, {0, 0, 1}};
  for (LightType type : kPositional) {
    for (const Vec3& att : attenuations) {
      double previous = std::numeric_limits<double>::infinity();
      for (int i = 1; i <= 1200; ++i) {
        const float d = range * static_cast<float>(i) / 1000.0f;
        const ReferenceSample s = shade_below(light_at(type, {0, 0, d}, range, att));
        const std::string what = name(type) + " attenuation [" + std::to_string(att[0]) + ", " +
                                 std::to_string(att[1]) + ", " + std::to_string(att[2]) + "] d " +
                                 std::to_string(d);
        if (d >= range) {
          EXPECT_EQ(s.rgb[0], 0.0) << what;
        } else {
          EXPECT_LT(s.rgb[0], previous) << what;
          EXPECT_GT(s.rgb[0], 0.0) << what;
        }
        previous = s.rgb[0];
      }
    }
  }
}

TEST(RangeWindow, AHugeRangeIsNoRangeExactly) {
  // Range 1e30 over lights and samples within a few units: d / range < 1e-28, so r - d rounds to
  // r, 1 + q and 1 + q^2 to 1, the window is exactly 1 and att times 1 is att. Bit equality over
  // random geometry, Phong and Blinn, point and spot lights with cones.
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<float> pos(-3.0f, 3.0f);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    std::vector<Light> with;
    std::vector<Light> without;
    for (int i = 0; i < 6; ++i) {
      const LightType type = i % 2 == 0 ? LightType::Point : LightType::Spot;
      Light l = light_at(type, {pos(rng), pos(rng), pos(rng)}, 0.0f, {0.5f, 0.25f, 0.125f});
      l.direction = {unit(rng), unit(rng), -1.0f};
      l.cutoff = 60.0f;
      l.ambient = {0.125f, 0.0625f, 0.25f};
      without.push_back(l);
      l.range = 1e30f;
      with.push_back(l);
    }
    SceneDesc a;
    a.eye = {0.5f, 1.0f, 6.0f};
    a.specular_model = model;
    a.materials = {glossy()};
    a.lights = with;
    SceneDesc b = a;
    b.lights = without;
    const Scene sa(a);
    const Scene sb(b);
    for (int i = 0; i < 200; ++i) {
      const DVec3 v{unit(rng), unit(rng), unit(rng)};
      const DVec3 n{unit(rng), unit(rng), unit(rng)};
      expect_same(shade_reference_sample(sa, v, n, 0), shade_reference_sample(sb, v, n, 0),
                  std::string(to_string(model)) + " sample " + std::to_string(i));
    }
  }
}

TEST(RangeWindow, HugeAndTinyDistancesGiveNoNaN) {
  // The window is tested against the range before d / range is formed, so a quotient of 1e83
  // (FLT_MAX over a subnormal range) never reaches the fourth power. Opposite corners of the
  // float range are 1.2e39 apart, beyond float but finite in double.
  struct Case {
    Vec3 light;
    DVec3 sample;
    float range;
    double expected;  // the window
  };
  const Case cases[] = {
      {{0, 0, 1e30f}, {0, 0, 0}, 1.0f, 0.0},
      {{0, 0, FLT_MAX}, {0, 0, 0}, kDenormMin, 0.0},
      {{FLT_MAX, FLT_MAX, FLT_MAX}, {-FLT_MAX, -FLT_MAX, -FLT_MAX}, FLT_MAX, 0.0},
      {{0, 0, 1e-30f}, {0, 0, 0}, 1.0f, 1.0},
      {{0, 0, 1.0f}, {0, 0, 0}, 1e30f, 1.0},
      {{0, 0, 1e30f}, {0, 0, 0}, FLT_MAX, 1.0},                // q^4 = 7e-35: 1 exactly
      {{0, 0, 1e-40f}, {0, 0, 0}, 2 * 1e-40f, 225.0 / 256.0},  // subnormal, doubled exactly
  };
  for (LightType type : kPositional) {
    for (const Case& c : cases) {
      Light with = light_at(type, c.light, c.range);
      Light without = light_at(type, c.light, 0.0f);
      with.cutoff = without.cutoff = 180.0f;  // the far corner is off any axis
      const ReferenceSample s = shade_reference_sample(scene_of({with}), c.sample, {0, 0, 1}, 0);
      const ReferenceSample plain =
          shade_reference_sample(scene_of({without}), c.sample, {0, 0, 1}, 0);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_TRUE(std::isfinite(s.rgb[ch])) << name(type) << " range " << c.range;
        // plain.ambient is the light's attenuation alone (k_c = 1: exactly 1).
        EXPECT_EQ(s.ambient[ch], c.expected * plain.ambient[ch])
            << name(type) << " range " << c.range << " light z " << c.light[2];
      }
    }
  }
}

TEST(RangeWindow, DirectionalLightsIgnoreTheRangeAndZeroMeansNone) {
  // Directional lights have no distance; the field is not part of their type and is ignored.
  // Range 0 and -0 both mean "no range".
  Light sun;
  sun.type = LightType::Directional;
  sun.direction = {0.0f, -0.6f, -0.8f};
  sun.ambient = {0.5f, 0.5f, 0.5f};
  Light sun_with_range = sun;
  sun_with_range.range = 1e-3f;
  const DVec3 v{0.5, 0.25, 0};
  const DVec3 n{0, 0, 1};
  expect_same(shade_reference_sample(scene_of({sun_with_range}, glossy()), v, n, 0),
              shade_reference_sample(scene_of({sun}, glossy()), v, n, 0), "directional");
  for (LightType type : kPositional) {
    expect_same(shade_below(light_at(type, {0, 0, 2}, -0.0f, {0, 0, 1}), glossy()),
                shade_below(light_at(type, {0, 0, 2}, 0.0f, {0, 0, 1}), glossy()),
                name(type) + " range -0");
  }
}

}  // namespace
}  // namespace clshade
