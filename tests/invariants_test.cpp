// Physical and algebraic invariants of the kernels, checked against closed forms rather than
// against the reference, so that a bug shared by both cannot pass.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

Context& context() { return test::context(); }

struct Mode {
  Precision precision;
  KernelShape shape;
};

class Invariants : public testing::TestWithParam<Mode> {
 protected:
  // Relative tolerance of one shading chain: float32 is about ten roundings of 2^-24 (1e-5
  // with headroom; the double reference is held to the same, looser than it needs); fast mode
  // promises 1e-3 relative (docs/NUMERICS.md).
  double kRel = 1e-5;
  void SetUp() override { kRel = GetParam().precision == Precision::Fast ? 1e-3 : 1e-5; }

  struct Result {
    std::vector<float> rgb, ambient, diffuse, specular;
  };

  Result shade(const Scene& scene, const SampleBuffer& s) {
    const std::size_t n = s.size();
    Result r{std::vector<float>(3 * n), std::vector<float>(3 * n), std::vector<float>(3 * n),
             std::vector<float>(3 * n)};
    Outputs out;
    out.rgb = r.rgb;
    out.ambient = r.ambient;
    out.diffuse = r.diffuse;
    out.specular = r.specular;
    ShadeOptions o;
    o.precision = GetParam().precision;
    o.shape = GetParam().shape;
    Shader(context()).shade(scene, s.view(), out, o);
    return r;
  }

  static SampleBuffer one_sample(Vec3 p, Vec3 n) {
    SampleBuffer s;
    s.resize(1);
    s.px[0] = p[0];
    s.py[0] = p[1];
    s.pz[0] = p[2];
    s.nx[0] = n[0];
    s.ny[0] = n[1];
    s.nz[0] = n[2];
    return s;
  }

  static Material matte() {
    Material m;
    m.name = "matte";
    m.diffuse = {0.8f, 0.5f, 0.25f};
    return m;
  }
};

TEST_P(Invariants, InverseSquareLawDoublingTheDistanceQuartersTheLight) {
  SceneDesc d;
  d.eye = {0, 5, 0};
  d.materials = {matte()};
  Light l;
  l.type = LightType::Point;
  l.position = {0, 0, 0};
  l.color = {4, 4, 4};
  l.attenuation = {0, 0, 1};
  d.lights = {l};
  Scene scene(d);
  // Samples straight above the light, facing it, at distances 0.5 .. 8 (n.L = 1 exactly).
  SampleBuffer s;
  s.resize(5);
  for (int i = 0; i < 5; ++i) {
    s.px[i] = 0;
    s.py[i] = 0.5f * static_cast<float>(1 << i);
    s.pz[i] = 0;
    s.nx[i] = 0;
    s.ny[i] = -1;
    s.nz[i] = 0;
  }
  Result r = shade(scene, s);
  for (int i = 0; i + 1 < 5; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double ratio = r.diffuse[3 * i + c] / static_cast<double>(r.diffuse[3 * (i + 1) + c]);
      EXPECT_NEAR(ratio, 4.0, 4.0 * kRel) << "distance " << s.py[i] << " channel " << c;
    }
  }
}

TEST_P(Invariants, NoDirectLightOutsideASpotCone) {
  SceneDesc d;
  d.eye = {0, 3, 3};
  Material m = matte();
  m.specular = {1, 1, 1};
  m.shininess = 4;
  d.materials = {m};
  Light l;
  l.type = LightType::Spot;
  l.position = {0, 2, 0};
  l.direction = {0, -1, 0};
  l.color = {10, 10, 10};
  l.cutoff = 20;
  l.exponent = 2;
  d.lights = {l};
  Scene scene(d);
  // On the floor y = 0 the cone's edge is at radius 2 tan(20 deg) = 0.728.
  SampleBuffer s;
  const float radii[] = {0.0f, 0.3f, 0.7f, 0.76f, 1.0f, 3.0f, 50.0f};
  s.resize(7);
  for (int i = 0; i < 7; ++i) {
    s.px[i] = radii[i];
    s.py[i] = 0;
    s.pz[i] = 0;
    s.nx[i] = 0;
    s.ny[i] = 1;
    s.nz[i] = 0;
  }
  Result r = shade(scene, s);
  for (int i = 0; i < 7; ++i) {
    const bool inside = radii[i] < 0.728f;
    for (int c = 0; c < 3; ++c) {
      if (inside) {
        EXPECT_GT(r.diffuse[3 * i + c], 0.0f) << "radius " << radii[i];
      } else {
        EXPECT_EQ(r.diffuse[3 * i + c], 0.0f) << "radius " << radii[i];
        EXPECT_EQ(r.specular[3 * i + c], 0.0f) << "radius " << radii[i];
      }
    }
  }
}

TEST_P(Invariants, LightBehindTheSurfaceGivesNoDiffuseOrSpecular) {
  std::mt19937 rng(31);
  for (LightType type : {LightType::Directional, LightType::Point, LightType::Spot}) {
    SceneDesc d;
    d.eye = {0, 2, 0};  // the eye in front, where a specular lobe would show
    Material m = matte();
    m.specular = {1, 1, 1};
    m.shininess = 1;
    d.materials = {m};
    Light l;
    l.type = type;
    l.position = {0.3f, -1.0f, 0.2f};  // below the surface y = 0, which faces +y
    l.direction = type == LightType::Directional ? Vec3{0, 1, 0} : Vec3{0, 1, 0};
    l.color = {5, 5, 5};
    l.cutoff = 180;
    d.lights = {l};
    Scene scene(d);
    SampleBuffer s = test::random_samples(rng, 50, 0);
    for (std::size_t i = 0; i < s.size(); ++i) {
      s.py[i] = 0;
      s.nx[i] = 0;
      s.ny[i] = 1;
      s.nz[i] = 0;
    }
    Result r = shade(scene, s);
    for (std::size_t k = 0; k < r.rgb.size(); ++k) {
      EXPECT_EQ(r.diffuse[k], 0.0f) << to_string(type) << " element " << k;
      EXPECT_EQ(r.specular[k], 0.0f) << to_string(type) << " element " << k;
    }
  }
}

TEST_P(Invariants, LightingIsAdditiveInTheLights) {
  std::mt19937 rng(32);
  Scene both = test::random_scene(rng, {2, 3, 3});
  SampleBuffer s = test::random_samples(rng, 257, 0);
  SceneDesc first = both.desc(), second = both.desc();
  first.lights.resize(4);
  second.lights.erase(second.lights.begin(), second.lights.begin() + 4);
  Result r12 = shade(both, s), r1 = shade(Scene(first), s), r2 = shade(Scene(second), s);
  for (std::size_t k = 0; k < r12.rgb.size(); ++k) {
    // The emission and global ambient belong to neither half: counted once in each result.
    const double shared = r1.ambient[k] + r2.ambient[k] - r12.ambient[k];
    const double sum_d = static_cast<double>(r1.diffuse[k]) + r2.diffuse[k];
    const double sum_s = static_cast<double>(r1.specular[k]) + r2.specular[k];
    EXPECT_NEAR(r12.diffuse[k], sum_d, kRel * (sum_d + 1e-3)) << "element " << k;
    EXPECT_NEAR(r12.specular[k], sum_s, kRel * (sum_s + 1e-3)) << "element " << k;
    EXPECT_GE(shared, -kRel) << "element " << k;
  }
}

TEST_P(Invariants, HeadOnLightAndMirrorViewGiveExactlyDiffusePlusSpecular) {
  // n.L = 1 and e = R = n: Lambert gives k_d c, Phong and Blinn give k_s c for any shininess.
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
    SceneDesc d;
    d.eye = {0, 0, 10};
    d.specular_model = model;
    Material m;
    m.name = "m";
    m.diffuse = {0.5f, 0.25f, 0.125f};
    m.specular = {0.75f, 0.5f, 1.0f};
    m.shininess = 100;
    d.materials = {m};
    Light l;
    l.type = LightType::Directional;
    l.direction = {0, 0, -1};
    l.color = {1, 2, 4};
    d.lights = {l};
    Result r = shade(Scene(d), one_sample({0, 0, 0}, {0, 0, 1}));
    for (int c = 0; c < 3; ++c) {
      const double want = m.diffuse[c] * l.color[c] + m.specular[c] * l.color[c];
      const double tol =
          GetParam().precision == Precision::Fast ? kRel * want : std::ldexp(want, -22);
      EXPECT_NEAR(r.rgb[c], want, tol) << to_string(model) << " channel " << c;
    }
  }
}

TEST_P(Invariants, EdgeCasesAreFiniteAndFollowTheDocumentedPolicy) {
  SceneDesc d;
  d.eye = {0, 0, 0};  // exactly at the first sample
  Material m;
  m.name = "m";
  m.ambient = {0.5f, 0.5f, 0.5f};
  m.diffuse = {1, 1, 1};
  m.specular = {1, 1, 1};
  m.shininess = 8;
  d.materials = {m};
  Light p;
  p.type = LightType::Point;
  p.position = {1, 0, 0};  // exactly at the second sample
  p.color = {3, 3, 3};
  p.ambient = {0.25f, 0.25f, 0.25f};
  p.attenuation = {1, 0, 1};
  d.lights = {p};
  SampleBuffer s;
  s.resize(3);
  const float pos[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const float nrm[3][3] = {{1, 0, 0}, {0, 0, 1}, {0, 0, 0}};  // the third: a zero normal
  for (int i = 0; i < 3; ++i) {
    s.px[i] = pos[i][0];
    s.py[i] = pos[i][1];
    s.pz[i] = pos[i][2];
    s.nx[i] = nrm[i][0];
    s.ny[i] = nrm[i][1];
    s.nz[i] = nrm[i][2];
  }
  Result r = shade(Scene(d), s);
  for (float v : r.rgb) EXPECT_TRUE(std::isfinite(v));
  // Eye at the sample: e = 0, so R.e = 0 and 0^8 = 0; the diffuse term is unaffected (n.L = 1
  // at distance 1 with attenuation 1 + d^2 = 2).
  EXPECT_NEAR(r.diffuse[0], 1.5f, 1.5 * kRel);
  EXPECT_EQ(r.specular[0], 0.0f);
  // Light at the sample: no direction, so no diffuse or specular; its ambient counts with
  // att = 1 / k_c = 1.
  EXPECT_EQ(r.diffuse[3], 0.0f);
  EXPECT_EQ(r.specular[3], 0.0f);
  EXPECT_NEAR(r.ambient[3], 0.5f * 0.25f, 0.125 * kRel);
  // Zero normal: no diffuse or specular, ambient only (distance sqrt 2: att = 1/3).
  EXPECT_EQ(r.diffuse[6], 0.0f);
  EXPECT_EQ(r.specular[6], 0.0f);
  EXPECT_NEAR(r.ambient[6], 0.5f * 0.25f / 3.0f, 0.05 * kRel);
}

INSTANTIATE_TEST_SUITE_P(AllModes, Invariants,
                         testing::Values(Mode{Precision::Precise, KernelShape::Vector},
                                         Mode{Precision::Precise, KernelShape::Scalar},
                                         Mode{Precision::Fast, KernelShape::Vector},
                                         Mode{Precision::Fast, KernelShape::Scalar},
                                         Mode{Precision::Reference, KernelShape::Vector},
                                         Mode{Precision::Reference, KernelShape::Scalar}),
                         [](const testing::TestParamInfo<Mode>& info) {
                           return std::string(to_string(info.param.precision)) + "_" +
                                  to_string(info.param.shape);
                         });

}  // namespace
}  // namespace clshade
