// The scalar reference against closed forms worked out by hand for each case. The reference is
// the ground truth for the kernels, so nothing here compares it with its own output except where
// the property under test is that two input layouts agree.
#include "clshade/reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/samples.hpp"
#include "clshade/scene.hpp"

namespace clshade {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kFltMin = 1.17549435e-38;
const double kInvSqrt2 = 1.0 / std::sqrt(2.0);

// Expected values are computed in double from the same float inputs; the reference reaches them
// through a different but short chain of roundings (normalisation, a few sums), so they agree to
// `ulps` units of the larger of the value and 1.
void expect_near(const DVec3& actual, const DVec3& expected, double ulps, const char* what) {
  for (int c = 0; c < 3; ++c) {
    const double tol = ulps * kEps * std::max(1.0, std::abs(expected[c]));
    EXPECT_NEAR(actual[c], expected[c], tol) << what << " channel " << c;
  }
}

void expect_zero(const DVec3& actual, const char* what) {
  for (int c = 0; c < 3; ++c) EXPECT_EQ(actual[c], 0.0) << what << " channel " << c;
}

void expect_finite(const ReferenceSample& s) {
  for (const DVec3* v : {&s.ambient, &s.diffuse, &s.specular, &s.rgb}) {
    for (double x : *v) EXPECT_TRUE(std::isfinite(x)) << x;
  }
}

DVec3 d3(const Vec3& v) { return {v[0], v[1], v[2]}; }
DVec3 mul(const Vec3& a, const Vec3& b) {
  return {double(a[0]) * b[0], double(a[1]) * b[1], double(a[2]) * b[2]};
}
DVec3 scale(double s, const DVec3& v) { return {s * v[0], s * v[1], s * v[2]}; }
DVec3 add(const DVec3& a, const DVec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
DVec3 add(const DVec3& a, const DVec3& b, const DVec3& c) { return add(add(a, b), c); }

// Colours chosen so that every product of two of them is exact in double.
const Vec3 kKa{0.5f, 0.25f, 0.75f};
const Vec3 kKd{0.5f, 0.25f, 0.125f};
const Vec3 kKs{0.25f, 0.75f, 0.5f};
const Vec3 kKe{0.125f, 0.0f, 0.0625f};
const Vec3 kLightColor{1.0f, 0.5f, 2.0f};
const Vec3 kLightAmbient{0.25f, 0.5f, 0.125f};
const Vec3 kGlobalAmbient{0.5f, 0.5f, 0.25f};

Material test_material(float shininess) {
  Material m;
  m.name = "test";
  m.ambient = kKa;
  m.diffuse = kKd;
  m.specular = kKs;
  m.emission = {0.0f, 0.0f, 0.0f};
  m.shininess = shininess;
  return m;
}

Light directional(Vec3 direction, Vec3 color = kLightColor, Vec3 ambient = {0, 0, 0}) {
  Light l;
  l.type = LightType::Directional;
  l.direction = direction;
  l.color = color;
  l.ambient = ambient;
  return l;
}

Light point(Vec3 position, Vec3 attenuation = {0, 0, 1}, Vec3 color = kLightColor,
            Vec3 ambient = {0, 0, 0}) {
  Light l;
  l.type = LightType::Point;
  l.position = position;
  l.attenuation = attenuation;
  l.color = color;
  l.ambient = ambient;
  return l;
}

Light spot(Vec3 position, Vec3 direction, float cutoff, float exponent,
           Vec3 ambient = kLightAmbient) {
  Light l;
  l.type = LightType::Spot;
  l.position = position;
  l.direction = direction;
  l.cutoff = cutoff;
  l.exponent = exponent;
  l.attenuation = {1, 0, 0};  // att = 1: isolates the spot factor
  l.color = kLightColor;
  l.ambient = ambient;
  return l;
}

SceneDesc desc_with(std::vector<Light> lights, Material m, Vec3 eye = {0, 0, 10}) {
  SceneDesc d;
  d.eye = eye;
  d.ambient = {0, 0, 0};
  d.specular_model = SpecularModel::Phong;
  d.clamp = false;
  d.materials = {std::move(m)};
  d.lights = std::move(lights);
  return d;
}

ReferenceSample at_origin(const SceneDesc& d, DVec3 normal = {0, 0, 1}) {
  return shade_reference_sample(Scene(d), {0, 0, 0}, normal, 0);
}

const DVec3 kZero{0, 0, 0};

TEST(Reference, NormalIncidenceWithEyeOnReflectionGivesDiffusePlusSpecular) {
  // n = L = R = e = +z: n.L = 1, R.e = 1, so S = 1 for any shininess.
  SceneDesc d = desc_with({directional({0, 0, -1}, kLightColor, kLightAmbient)},
                          test_material(7.5f), {0, 0, 5});
  d.materials[0].emission = kKe;
  d.ambient = kGlobalAmbient;
  const ReferenceSample s = at_origin(d);
  const DVec3 ambient = add(d3(kKe), mul(kKa, kGlobalAmbient), mul(kKa, kLightAmbient));
  expect_near(s.ambient, ambient, 4, "ambient");
  expect_near(s.diffuse, mul(kKd, kLightColor), 4, "diffuse");
  expect_near(s.specular, mul(kKs, kLightColor), 4, "specular");
  expect_near(s.rgb, add(ambient, mul(kKd, kLightColor), mul(kKs, kLightColor)), 4, "rgb");
}

TEST(Reference, InverseSquareLaw) {
  // Attenuation (0, 0, 1): att = 1 / dist^2, on diffuse, specular and the light's ambient alike.
  auto shade_at = [](float dist) {
    return at_origin(
        desc_with({point({0, 0, dist}, {0, 0, 1}, kLightColor, kLightAmbient)}, test_material(3)));
  };
  const ReferenceSample near = shade_at(2.0f);
  const ReferenceSample far = shade_at(4.0f);
  expect_near(near.diffuse, scale(0.25, mul(kKd, kLightColor)), 4, "diffuse at 2");
  expect_near(near.specular, scale(0.25, mul(kKs, kLightColor)), 4, "specular at 2");
  expect_near(near.ambient, scale(0.25, mul(kKa, kLightAmbient)), 4, "ambient at 2");
  expect_near(far.diffuse, scale(1.0 / 16, mul(kKd, kLightColor)), 4, "diffuse at 4");
  expect_near(far.specular, scale(1.0 / 16, mul(kKs, kLightColor)), 4, "specular at 4");
  for (int c = 0; c < 3; ++c) {
    // Powers of two throughout, so doubling the distance quarters the result exactly.
    EXPECT_EQ(far.rgb[c] * 4, near.rgb[c]) << c;
  }
}

TEST(Reference, GeneralAttenuation) {
  // (k_c, k_l, k_q) = (0.5, 0.25, 0.125) at dist 2: 0.5 + 0.5 + 0.5 = 1.5, att = 2/3.
  const ReferenceSample s =
      at_origin(desc_with({point({0, 0, 2}, {0.5f, 0.25f, 0.125f})}, test_material(3)));
  expect_near(s.diffuse, scale(2.0 / 3.0, mul(kKd, kLightColor)), 4, "diffuse");
  expect_near(s.specular, scale(2.0 / 3.0, mul(kKs, kLightColor)), 4, "specular");
}

TEST(Reference, SpotInsideAndOutsideCone) {
  // Light at (0,0,1) aiming down at the sample (1,0,0): 45 degrees off the axis, n.L = 1/sqrt 2.
  auto shade = [](float cutoff) {
    return shade_reference_sample(
        Scene(desc_with({spot({0, 0, 1}, {0, 0, -1}, cutoff, 0.0f)}, test_material(1))), {1, 0, 0},
        {0, 0, 1}, 0);
  };
  const ReferenceSample inside = shade(45.01f);
  expect_near(inside.diffuse, scale(kInvSqrt2, mul(kKd, kLightColor)), 4, "inside diffuse");
  expect_near(inside.ambient, mul(kKa, kLightAmbient), 4, "inside ambient");
  const ReferenceSample outside = shade(44.99f);
  expect_zero(outside.diffuse, "outside diffuse");
  expect_zero(outside.specular, "outside specular");
  expect_zero(outside.ambient, "outside ambient");  // the cone gates the light's ambient too
}

TEST(Reference, SpotCutoff90IsAHalfSpaceExcludingItsBoundary) {
  // Light at the origin aiming down -z; cos(90) is exactly 0 and cs <= 0 is outside.
  const Scene scene(desc_with({spot({0, 0, 0}, {0, 0, -1}, 90.0f, 2.0f)}, test_material(1)));
  const DVec3 up{0, 0, 1};
  const ReferenceSample on_boundary = shade_reference_sample(scene, {1, 0, 0}, up, 0);
  expect_zero(on_boundary.ambient, "boundary ambient");
  const ReferenceSample behind = shade_reference_sample(scene, {1, 0, 1}, up, 0);
  expect_zero(behind.ambient, "behind ambient");
  // 45 degrees below: cs = 1/sqrt 2, spot = cs^2 = 1/2; n.L = 1/sqrt 2.
  const ReferenceSample below = shade_reference_sample(scene, {1, 0, -1}, up, 0);
  expect_near(below.ambient, scale(0.5, mul(kKa, kLightAmbient)), 4, "below ambient");
  expect_near(below.diffuse, scale(0.5 * kInvSqrt2, mul(kKd, kLightColor)), 4, "below diffuse");
}

TEST(Reference, SpotCutoff0LightsNothingEvenOnItsAxis) {
  // cos(0) is exactly 1 and cs <= 1 always, so the cone is empty.
  const ReferenceSample s =
      at_origin(desc_with({spot({0, 0, 2}, {0, 0, -1}, 0.0f, 0.0f)}, test_material(1)));
  expect_zero(s.ambient, "ambient");
  expect_zero(s.diffuse, "diffuse");
  expect_zero(s.specular, "specular");
}

TEST(Reference, SpotCutoff180HasNoConeAndIgnoresTheExponent) {
  // Aimed straight away from the sample with a steep exponent: still spot = 1.
  const ReferenceSample s =
      at_origin(desc_with({spot({0, 0, 2}, {0, 0, 1}, 180.0f, 50.0f)}, test_material(1)));
  expect_near(s.ambient, mul(kKa, kLightAmbient), 4, "ambient");
  expect_near(s.diffuse, mul(kKd, kLightColor), 4, "diffuse");
  expect_near(s.specular, mul(kKs, kLightColor), 4, "specular");
}

TEST(Reference, SpotExponent) {
  // Axis (0,-3,-4)/5 against L = +z: cs = 0.8, inside a 60 degree cone; n.L = 1.
  for (float exponent : {0.0f, 0.5f, 2.0f, 10.0f}) {
    const ReferenceSample s =
        at_origin(desc_with({spot({0, 0, 2}, {0, -3, -4}, 60.0f, exponent)}, test_material(1)));
    const double k = std::pow(0.8, double(exponent));
    // 0.8 itself carries a couple of ulp, which pow multiplies by the exponent.
    const double ulps = 4 + 4 * exponent;
    expect_near(s.ambient, scale(k, mul(kKa, kLightAmbient)), ulps, "ambient");
    expect_near(s.diffuse, scale(k, mul(kKd, kLightColor)), ulps, "diffuse");
  }
}

TEST(Reference, LightBehindTheSurfaceGivesOnlyItsAmbient) {
  for (const Light& light : {directional({0, 0, 1}, kLightColor, kLightAmbient),
                             point({0, 0, -2}, {1, 0, 0}, kLightColor, kLightAmbient)}) {
    // Shininess 0 would give S = 1 if the n.L <= 0 rule did not come first.
    const ReferenceSample s = at_origin(desc_with({light}, test_material(0)));
    expect_zero(s.diffuse, "diffuse");
    expect_zero(s.specular, "specular");
    expect_near(s.ambient, mul(kKa, kLightAmbient), 4, "ambient");
  }
}

TEST(Reference, BlinnHalfVectorAndPhongOnTheSameGeometry) {
  // L = n = +z, e = (1,0,1)/sqrt 2 (45 degrees). Blinn: h is 22.5 degrees off n, so
  // n.h = cos 22.5 and (n.h)^2 = (1 + cos 45) / 2. Phong: R = n, R.e = cos 45 = 1/sqrt 2.
  for (float p : {2.0f, 8.0f}) {
    SceneDesc d = desc_with({directional({0, 0, -1})}, test_material(p), {10, 0, 10});
    d.specular_model = SpecularModel::Blinn;
    const double blinn = std::pow((1.0 + kInvSqrt2) / 2.0, p / 2.0);
    // x carries a few ulp from normalising L + e; pow multiplies relative error by p.
    const double ulps = 4 + 4 * p;
    const ReferenceSample b = at_origin(d);
    expect_near(b.specular, scale(blinn, mul(kKs, kLightColor)), ulps, "blinn specular");
    expect_near(b.diffuse, mul(kKd, kLightColor), 4, "blinn diffuse");

    d.specular_model = SpecularModel::Phong;
    const double phong = std::pow(0.5, p / 2.0);
    const ReferenceSample ph = at_origin(d);
    expect_near(ph.specular, scale(phong, mul(kKs, kLightColor)), ulps, "phong specular");
  }
}

TEST(Reference, BlinnClampsAHalfVectorBelowTheSurface) {
  // L = (0, 3, 4)/5 and the eye straight below: L + e = (0, 0.6, -0.2), so n.h < 0 and clamps
  // to 0. Without the clamp a fractional shininess would give NaN.
  SceneDesc d = desc_with({directional({0, -3, -4})}, test_material(2.5f), {0, 0, -5});
  d.specular_model = SpecularModel::Blinn;
  const ReferenceSample s = at_origin(d);
  expect_finite(s);
  expect_zero(s.specular, "specular");
  expect_near(s.diffuse, scale(0.8, mul(kKd, kLightColor)), 4, "diffuse");
  d.materials[0].shininess = 0;  // pow(0, 0) = 1
  expect_near(at_origin(d).specular, mul(kKs, kLightColor), 4, "specular, shininess 0");
}

TEST(Reference, PhongReflectsAboutTheNormal) {
  // L = (0, 3, 4)/5, n = +z, n.L = 0.8: R = 1.6 n - L = (0, -3, 4)/5.
  auto specular_seen_from = [](Vec3 eye) {
    return at_origin(desc_with({directional({0, -3, -4})}, test_material(3), eye)).specular;
  };
  // Eye on R: S = 1. Eye on n: R.e = 0.8. Eye on L: R.e = (-9 + 16)/25 = 0.28.
  // Each cosine carries a couple of ulp, which the cube triples.
  expect_near(specular_seen_from({0, -3, 4}), mul(kKs, kLightColor), 8, "eye on R");
  expect_near(specular_seen_from({0, 0, 7}), scale(0.512, mul(kKs, kLightColor)), 16, "eye on n");
  expect_near(specular_seen_from({0, 6, 8}), scale(std::pow(0.28, 3), mul(kKs, kLightColor)), 16,
              "eye on L");
}

TEST(Reference, PhongShininessZeroGivesFullSpecularWhereverTheLightReaches) {
  // The eye below the surface: R.e = -1 clamps to 0, and pow(0, 0) = 1.
  const ReferenceSample lit =
      at_origin(desc_with({directional({0, 0, -1})}, test_material(0), {0, 0, -5}));
  expect_near(lit.specular, mul(kKs, kLightColor), 4, "specular");
  // The same at a fractional shininess: 0^2.5 = 0 (unclamped, (-1)^2.5 would be NaN).
  const ReferenceSample dark =
      at_origin(desc_with({directional({0, 0, -1})}, test_material(2.5f), {0, 0, -5}));
  expect_finite(dark);
  expect_zero(dark.specular, "specular, shininess 2.5");
  // Grazing light: n.L = 0 exactly, so no specular even at shininess 0.
  const ReferenceSample grazing =
      at_origin(desc_with({directional({1, 0, 0})}, test_material(0), {0, 0, -5}));
  expect_zero(grazing.specular, "grazing specular");
  expect_zero(grazing.diffuse, "grazing diffuse");
}

TEST(Reference, LightsAdd) {
  const Vec3 c1{1, 0.5f, 0.25f}, c2{2, 4, 8}, c3{0.5f, 0.5f, 0.5f};
  const Vec3 a1{0.25f, 0, 0}, a2{0, 0.5f, 0}, a3{0, 0, 1};
  SceneDesc d = desc_with({directional({0, 0, -1}, c1, a1), point({0, 0, 2}, {0, 0, 1}, c2, a2),
                           directional({0, 0, 1}, c3, a3)},  // behind: ambient only
                          test_material(5));
  d.materials[0].emission = kKe;
  d.ambient = kGlobalAmbient;
  const ReferenceSample s = at_origin(d);
  // Light 1 at att 1, light 2 at att 1/4, light 3 ambient only; S = 1 for both lit lights.
  const DVec3 lit = add(d3(c1), scale(0.25, d3(c2)));
  const DVec3 amb = add(d3(a1), scale(0.25, d3(a2)), d3(a3));
  const DVec3 k_a_amb{kKa[0] * amb[0], kKa[1] * amb[1], kKa[2] * amb[2]};
  const DVec3 ambient = add(d3(kKe), mul(kKa, kGlobalAmbient), k_a_amb);
  const DVec3 diffuse{kKd[0] * lit[0], kKd[1] * lit[1], kKd[2] * lit[2]};
  const DVec3 specular{kKs[0] * lit[0], kKs[1] * lit[1], kKs[2] * lit[2]};
  expect_near(s.ambient, ambient, 4, "ambient");
  expect_near(s.diffuse, diffuse, 4, "diffuse");
  expect_near(s.specular, specular, 4, "specular");
  expect_near(s.rgb, add(ambient, diffuse, specular), 4, "rgb");
}

TEST(Reference, ClampLimitsOnlyTheBeautyOutput) {
  // Diffuse + specular = (kd + ks) c with c = (4, 1, 0.5): (3, 1, 0.3125).
  const Vec3 c{4, 1, 0.5f};
  SceneDesc d = desc_with({directional({0, 0, -1}, c)}, test_material(1));
  const DVec3 sum = add(mul(kKd, c), mul(kKs, c));
  const ReferenceSample hdr = at_origin(d);
  expect_near(hdr.rgb, sum, 4, "unclamped rgb");
  d.clamp = true;
  const ReferenceSample ldr = at_origin(d);
  expect_near(ldr.rgb, {1.0, 1.0, sum[2]}, 4, "clamped rgb");
  expect_near(ldr.diffuse, mul(kKd, c), 4, "diffuse stays unclamped");
  expect_near(ldr.specular, mul(kKs, c), 4, "specular stays unclamped");
}

TEST(Reference, EmissionAndGlobalAmbientWithoutLights) {
  SceneDesc d = desc_with({}, test_material(1));
  d.materials[0].emission = kKe;
  d.ambient = kGlobalAmbient;
  const ReferenceSample s = at_origin(d);
  const DVec3 ambient = add(d3(kKe), mul(kKa, kGlobalAmbient));
  expect_near(s.ambient, ambient, 2, "ambient");
  expect_near(s.rgb, ambient, 2, "rgb");
  expect_zero(s.diffuse, "diffuse");
  expect_zero(s.specular, "specular");
}

TEST(Reference, ZeroNormalGetsNoDiffuseOrSpecular) {
  // Shininess 0 is the worst case: pow(0, 0) = 1 would leak specular without the n.L rule.
  SceneDesc d = desc_with({directional({0, 0, -1}, kLightColor, kLightAmbient)}, test_material(0));
  d.ambient = kGlobalAmbient;
  const ReferenceSample s = at_origin(d, {0, 0, 0});
  expect_finite(s);
  expect_zero(s.diffuse, "diffuse");
  expect_zero(s.specular, "specular");
  expect_near(s.ambient, add(mul(kKa, kGlobalAmbient), mul(kKa, kLightAmbient)), 4, "ambient");
}

TEST(Reference, LightExactlyAtTheSampleStaysFinite) {
  const DVec3 v{1, 2, 3};
  const DVec3 n{0, 0, 1};
  // L is the zero vector, so only the light's ambient remains; with no constant term the
  // denominator is floored at FLT_MIN.
  const Scene inverse_square(
      desc_with({point({1, 2, 3}, {0, 0, 1}, kLightColor, kLightAmbient)}, test_material(0)));
  const ReferenceSample s = shade_reference_sample(inverse_square, v, n, 0);
  expect_finite(s);
  expect_zero(s.diffuse, "diffuse");
  expect_zero(s.specular, "specular");
  expect_near(s.ambient, scale(1.0 / kFltMin, mul(kKa, kLightAmbient)), 4, "ambient");

  // A constant term of 0.5 gives att = 2.
  const Scene constant(
      desc_with({point({1, 2, 3}, {0.5f, 1, 1}, kLightColor, kLightAmbient)}, test_material(0)));
  expect_near(shade_reference_sample(constant, v, n, 0).ambient,
              scale(2.0, mul(kKa, kLightAmbient)), 4, "ambient with k_c");

  // A spot at the sample: cs = 0, outside any cone up to 90 degrees; no cone at 180.
  Light narrow = spot({1, 2, 3}, {0, 0, -1}, 45.0f, 1.0f);
  Light no_cone = spot({1, 2, 3}, {0, 0, -1}, 180.0f, 1.0f);
  const ReferenceSample in_narrow =
      shade_reference_sample(Scene(desc_with({narrow}, test_material(0))), v, n, 0);
  expect_finite(in_narrow);
  expect_zero(in_narrow.ambient, "narrow spot ambient");
  const ReferenceSample in_no_cone =
      shade_reference_sample(Scene(desc_with({no_cone}, test_material(0))), v, n, 0);
  expect_near(in_no_cone.ambient, mul(kKa, kLightAmbient), 4, "no-cone spot ambient");
  expect_zero(in_no_cone.diffuse, "no-cone spot diffuse");
}

TEST(Reference, EyeExactlyAtTheSampleStaysFinite) {
  // e is the zero vector. L = (0, 3, 4)/5, n.L = 0.8.
  const Light light = directional({0, -3, -4});
  SceneDesc d = desc_with({light}, test_material(8), {0, 0, 0});
  // Phong: R.e = 0, so S = 0^8 = 0.
  ReferenceSample s = at_origin(d);
  expect_finite(s);
  expect_near(s.diffuse, scale(0.8, mul(kKd, kLightColor)), 4, "phong diffuse");
  expect_zero(s.specular, "phong specular");
  // Phong at shininess 0: S = 0^0 = 1.
  d.materials[0].shininess = 0;
  s = at_origin(d);
  expect_near(s.specular, mul(kKs, kLightColor), 4, "phong specular, shininess 0");
  // Blinn: h = normalize(L) = L, so S = (n.L)^2 = 0.64.
  d.materials[0].shininess = 2;
  d.specular_model = SpecularModel::Blinn;
  s = at_origin(d);
  expect_finite(s);
  expect_near(s.specular, scale(0.64, mul(kKs, kLightColor)), 8, "blinn specular");
}

TEST(Reference, NormalLengthDoesNotMatter) {
  // n = (1,0,1)/sqrt 2, L = +z: n.L = 1/sqrt 2, R = sqrt 2 n - L = +x, the eye on +x: S = 1.
  // (1,0,1) scaled by one float keeps exactly the same direction, from the float range's
  // subnormal end to near its top.
  const Scene scene(desc_with({directional({0, 0, -1})}, test_material(4), {10, 0, 0}));
  for (float len : {1.0f, 1e-20f, 1e20f, 1e-38f, 3e38f}) {
    const ReferenceSample s = shade_reference_sample(scene, {0, 0, 0}, {len, 0, len}, 0);
    SCOPED_TRACE(len);
    expect_near(s.diffuse, scale(kInvSqrt2, mul(kKd, kLightColor)), 4, "diffuse");
    expect_near(s.specular, mul(kKs, kLightColor), 4, "specular");
  }
  for (float len : {1e-20f, 1e20f}) {
    const ReferenceSample s = shade_reference_sample(scene, {0, 0, 0}, {0, 0, len}, 0);
    expect_near(s.diffuse, mul(kKd, kLightColor), 0, "axis-aligned diffuse");
  }
}

// Four samples in different situations, for the whole-array entry point.
SampleBuffer four_samples() {
  SampleBuffer b;
  b.px = {0, 1, -2, 0.5f};
  b.py = {0, 0, 3, -1};
  b.pz = {0, -1, 0.25f, 2};
  b.nx = {0, 0.3f, -1, 0};
  b.ny = {0, 0.1f, 2, 0};
  b.nz = {1, 1, 0.5f, 1e20f};
  return b;
}

Scene mixed_scene() {
  SceneDesc d =
      desc_with({directional({0, -3, -4}, kLightColor, kLightAmbient),
                 point({1, 2, 3}, {0.5f, 0.25f, 0.125f}), spot({0, 0, 4}, {0, 0, -1}, 30.0f, 2.0f)},
                test_material(16), {0.5f, 1, 6});
  d.materials[0].emission = kKe;
  d.ambient = kGlobalAmbient;
  return Scene(d);
}

TEST(Reference, PlanarAndInterleavedInputsAgree) {
  const SampleBuffer b = four_samples();
  const std::size_t n = b.size();
  // xyzw, 16-byte stride; w is garbage that must be ignored.
  std::vector<float> pos, nrm;
  for (std::size_t i = 0; i < n; ++i) {
    pos.insert(pos.end(), {b.px[i], b.py[i], b.pz[i], std::nanf("")});
    nrm.insert(nrm.end(), {b.nx[i], b.ny[i], b.nz[i], -7.0f});
  }
  Samples interleaved;
  interleaved.positions = Vec3Input::interleaved(pos.data(), n, 16);
  interleaved.normals = Vec3Input::interleaved(nrm.data(), n, 16);

  const Scene scene = mixed_scene();
  std::vector<double> out_p[4], out_i[4];
  for (int k = 0; k < 4; ++k) {
    out_p[k].assign(3 * n, -1.0);
    out_i[k].assign(3 * n, -2.0);
  }
  shade_reference(scene, b.view(), out_p[0].data(), out_p[1].data(), out_p[2].data(),
                  out_p[3].data());
  shade_reference(scene, interleaved, out_i[0].data(), out_i[1].data(), out_i[2].data(),
                  out_i[3].data());
  for (int k = 0; k < 4; ++k) {
    for (std::size_t j = 0; j < 3 * n; ++j) {
      // The same floats reach the same code: bit-identical.
      EXPECT_EQ(out_p[k][j], out_i[k][j]) << "output " << k << " element " << j;
      EXPECT_TRUE(std::isfinite(out_p[k][j]));
    }
  }
  // Sample 0 (origin, +z) against its closed form: the directional light gives n.L = 0.8, the
  // point light 3/sqrt 14 at its attenuation, and the spot (on its axis, att 1) gives 1.
  const double pl_dist = std::sqrt(14.0);
  const double pl_att = 1.0 / (0.5 + 0.25 * pl_dist + 0.125 * 14.0);
  const double pl_ndotl = 3.0 / pl_dist;
  const DVec3 expected_diffuse = scale(0.8 + pl_att * pl_ndotl + 1.0, mul(kKd, kLightColor));
  expect_near({out_p[2][0], out_p[2][1], out_p[2][2]}, expected_diffuse, 8, "sample 0 diffuse");
}

TEST(Reference, MaskedOutSamplesGetZeroInEveryOutput) {
  SampleBuffer b = four_samples();
  b.mask = {1, 0, 1, 0};
  const Scene scene = mixed_scene();
  const std::size_t n = b.size();
  std::vector<double> out[4];
  for (auto& o : out) o.assign(3 * n, std::nan(""));
  shade_reference(scene, b.view(), out[0].data(), out[1].data(), out[2].data(), out[3].data());
  for (std::size_t i : {1u, 3u}) {
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(out[k][3 * i + c], 0.0) << i << " " << k << " " << c;
    }
  }
  // Shaded sample 0: emission + k_a c_a, plus k_a a_i from the directional light and from the
  // spot (on its axis, att 1); the point light has no ambient.
  const DVec3 ambient = add(d3(kKe), mul(kKa, kGlobalAmbient), scale(2.0, mul(kKa, kLightAmbient)));
  expect_near({out[1][0], out[1][1], out[1][2]}, ambient, 4, "sample 0 ambient");
  for (double x : out[0]) EXPECT_TRUE(std::isfinite(x));

  // The optional outputs may be left out.
  std::vector<double> rgb_only(3 * n, -1.0);
  shade_reference(scene, b.view(), rgb_only.data());
  for (std::size_t j = 0; j < 3 * n; ++j) EXPECT_EQ(rgb_only[j], out[0][j]) << j;
}

TEST(Reference, MaterialIndicesSelectMaterials) {
  SceneDesc d = desc_with({directional({0, 0, -1})}, test_material(1));
  Material bright = test_material(1);
  bright.diffuse = {1, 0.75f, 0.625f};
  d.materials.push_back(bright);
  const Scene scene(d);
  SampleBuffer b;
  b.resize(2);
  b.nz = {1, 1};
  const std::uint16_t idx[2] = {1, 0};
  Samples s = b.view();
  s.material_u16 = idx;
  s.material_count = 2;
  std::vector<double> rgb(6), diffuse(6);
  shade_reference(scene, s, rgb.data(), nullptr, diffuse.data());
  expect_near({diffuse[0], diffuse[1], diffuse[2]}, mul(bright.diffuse, kLightColor), 0, "m1");
  expect_near({diffuse[3], diffuse[4], diffuse[5]}, mul(kKd, kLightColor), 0, "m0");
}

template <typename F>
std::string input_error_message(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

TEST(Reference, MaterialIndexOutOfRangeThrows) {
  const Scene scene(desc_with({directional({0, 0, -1})}, test_material(1)));  // one material
  SampleBuffer b;
  b.resize(3);
  b.nz = {1, 1, 1};
  b.material = {0, 0, 7};
  std::vector<double> rgb(9, -1.0);
  const std::string msg =
      input_error_message([&] { shade_reference(scene, b.view(), rgb.data()); });
  EXPECT_NE(msg.find("sample 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find('7'), std::string::npos) << msg;
  // Checked before any sample is shaded.
  for (double x : rgb) EXPECT_EQ(x, -1.0);

  const std::uint16_t idx16[3] = {0, 1, 0};
  Samples s = b.view();
  s.material_u32 = nullptr;
  s.material_u16 = idx16;
  const std::string msg16 = input_error_message([&] { shade_reference(scene, s, rgb.data()); });
  EXPECT_NE(msg16.find("sample 1"), std::string::npos) << msg16;

  EXPECT_THROW(shade_reference_sample(scene, {0, 0, 0}, {0, 0, 1}, 1), InputError);

  // A masked-out sample is never shaded, so its index is not looked at.
  b.mask = {1, 1, 0};
  EXPECT_NO_THROW(shade_reference(scene, b.view(), rgb.data()));
}

TEST(Reference, MismatchedLengthsThrowNamingBoth) {
  const Scene scene(desc_with({directional({0, 0, -1})}, test_material(1)));
  SampleBuffer b;
  b.resize(5);
  std::vector<double> rgb(15);

  Samples normals_short = b.view();
  normals_short.normals.count = 4;
  std::string msg = input_error_message([&] { shade_reference(scene, normals_short, rgb.data()); });
  EXPECT_NE(msg.find('5'), std::string::npos) << msg;
  EXPECT_NE(msg.find('4'), std::string::npos) << msg;

  const std::uint32_t idx[3] = {0, 0, 0};
  Samples materials_short = b.view();
  materials_short.material_u32 = idx;
  materials_short.material_count = 3;
  msg = input_error_message([&] { shade_reference(scene, materials_short, rgb.data()); });
  EXPECT_NE(msg.find('5'), std::string::npos) << msg;
  EXPECT_NE(msg.find('3'), std::string::npos) << msg;

  const std::uint8_t mask[6] = {1, 1, 1, 1, 1, 1};
  Samples mask_long = b.view();
  mask_long.mask = mask;
  mask_long.mask_count = 6;
  msg = input_error_message([&] { shade_reference(scene, mask_long, rgb.data()); });
  EXPECT_NE(msg.find('5'), std::string::npos) << msg;
  EXPECT_NE(msg.find('6'), std::string::npos) << msg;
}

}  // namespace
}  // namespace clshade
