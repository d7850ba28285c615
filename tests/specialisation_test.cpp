// The specialised kernel against the generic one: the same light order, the same arithmetic per
// light and the same power path per work-item (kernels/model.cl), so the same bits, in every
// precision, shape and storage. An image sequence does not change when the program does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

// Random scenes across the feature combinations: each light kind alone and mixed, every
// attenuation form, ranges, the three specular cases, integer (one or several) and non-integer
// shininess, one material or a table, ambient light colours or none.
Scene combination_scene(int combo, std::mt19937& rng, int* materials, bool lit, float shininess) {
  const Vec3 forms[] = {{1, 0, 0}, {2, 0, 0}, {0.5f, 0.3f, 0}, {0, 0, 1}, {1, 0.1f, 0.01f}};
  const int kinds = combo % 7 + 1;  // bit 0 directional, bit 1 point, bit 2 spot
  test::SceneRecipe r;
  r.directional = (kinds & 1) ? 2 : 0;
  r.point = (kinds & 2) ? 3 : 0;
  r.spot = (kinds & 4) ? 3 : 0;
  if (!lit) r.directional = r.point = r.spot = 0;
  r.model = (combo % 2) ? SpecularModel::Blinn : SpecularModel::Phong;
  r.materials = (combo % 3 == 0) ? 1 : 4;
  *materials = r.materials > 1 ? r.materials : 0;
  SceneDesc d = test::random_scene(rng, r).desc();
  for (std::size_t i = 0; i < d.lights.size(); ++i) {
    d.lights[i].attenuation = forms[(combo + i) % 5];
    if (combo % 6 == 5 && d.lights[i].type != LightType::Directional) d.lights[i].range = 2.5f;
    if (combo % 4 == 3) d.lights[i].ambient = {0, 0, 0};
  }
  const int power = combo % 4;  // 0: one integer, 1: several integers, 2 and 3: any
  for (std::size_t k = 0; k < d.materials.size(); ++k) {
    Material& m = d.materials[k];
    if (power == 0) m.shininess = 24;
    if (power == 1) m.shininess = std::round(m.shininess);
    if (combo % 5 == 4) m.specular = {0, 0, 0};  // matte
    if (shininess > 0) m.shininess = shininess;
  }
  if (power == 0 && d.materials.size() > 1) d.materials[1].specular = {0, 0, 0};
  return Scene(d);
}

struct Mode {
  Precision precision;
  KernelShape shape;
  bool half;
  unsigned width = 0;  // ShadeOptions::vector_width
};

// `shininess` > 0 replaces every material's.
void expect_identical(int combo, const Mode& mode, bool lit = true, float shininess = 0) {
  Shader shader(test::context());
  std::mt19937 rng(52 + combo);
  int materials = 0;
  const Scene scene = combination_scene(combo, rng, &materials, lit, shininess);
  // 517: the vector kernel's last work-item is short.
  SampleBuffer s = test::random_samples(rng, 517, materials);
  const std::size_t n = s.size();
  std::vector<float> spec(3 * n, -1.0f), gen(3 * n, -2.0f), spec_d(3 * n), gen_d(3 * n);
  std::vector<float> spec_s(3 * n), gen_s(3 * n);
  ShadeOptions o;
  o.precision = mode.precision;
  o.shape = mode.shape;
  o.half_storage = mode.half;
  o.vector_width = mode.width;
  o.specialise = Specialise::Always;
  Outputs out;
  out.rgb = spec;
  out.diffuse = spec_d;
  out.specular = spec_s;
  EXPECT_TRUE(shader.shade(scene, s.view(), out, o).specialised);
  o.specialise = Specialise::Never;
  out.rgb = gen;
  out.diffuse = gen_d;
  out.specular = gen_s;
  shader.shade(scene, s.view(), out, o);
  for (const auto& [a, b, what] : {std::tuple{&spec, &gen, "rgb"},
                                   {&spec_d, &gen_d, "diffuse"},
                                   {&spec_s, &gen_s, "specular"}}) {
    std::size_t differ = 0, first = 0;
    for (std::size_t k = 0; k < 3 * n; ++k) {
      if (std::memcmp(&(*a)[k], &(*b)[k], sizeof(float)) != 0 && differ++ == 0) first = k;
    }
    EXPECT_EQ(differ, 0u) << "combination " << combo << (lit ? "" : " without lights") << " "
                          << to_string(mode.precision) << " " << to_string(mode.shape)
                          << (mode.half ? " half" : "") << " width " << mode.width << ": " << what
                          << " differs in " << differ << " values, first at " << first
                          << ": specialised " << (*a)[first] << ", generic " << (*b)[first];
  }
}

TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsOnEveryFeatureCombination) {
  for (int combo = 0; combo < 24; ++combo)
    expect_identical(combo, {Precision::Precise, KernelShape::Vector, false});
}

// Every precision, shape and storage, on a few combinations (each is a program of its own).
TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsInEveryMode) {
  for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast})
    for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar})
      for (bool half : {false, true}) {
        if (half && p == Precision::Reference) continue;
        for (int combo : {5, 10}) expect_identical(combo, {p, shape, half});
      }
}

// The power of one non-integer shininess that the host fits (host/lib/power_fit.hpp): the
// specialised kernel squares for its integer part in straight-line code (CLSHADE_SPLIT_N) and
// evaluates its fit's terms (CLSHADE_SPLIT_DEGREE), the generic one squares in a loop over the
// bits of the material's and evaluates all five terms, those above the fit's degree 0: the same
// products in the same order, the zero terms changing no bit. Combinations 3 and 6 have one
// material (the split power's case), 10 four materials of the same shininess (work-items whose
// lanes share one of them take it, the others exp2 and log2). Fast fits 11.5 with degree 5 and
// 100.3 with a cubic.
TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsWithFastsSplitPower) {
  for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar})
    for (bool half : {false, true})
      for (float shininess : {11.5f, 100.3f})
        for (int combo : {3, 6, 10})
          expect_identical(combo, {Precision::Fast, shape, half}, true, shininess);
}

// Precise fits 22.5 with degree 5 and 31.5 with a quartic.
TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsWithPrecisesSplitPower) {
  for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar})
    for (bool half : {false, true})
      for (float shininess : {22.5f, 31.5f})
        for (int combo : {3, 6, 10})
          expect_identical(combo, {Precision::Precise, shape, half}, true, shininess);
}

// Work-items of one block of 16 samples and of two (AVX-512's default), whatever the device:
// the blocks share the light loop, each with its own sums, so both kernels still agree.
TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsAtEachWorkItemWidth) {
  for (unsigned width : {16u, 32u})
    for (Precision p : {Precision::Precise, Precision::Fast})
      for (int combo : {3, 5, 10}) expect_identical(combo, {p, KernelShape::Vector, false, width});
}

// Two blocks of 16 samples per work-item compute each block as a work-item of 16 would: the same
// per-lane arithmetic, the same light order. The light positions here are ordinary, so no
// work-item takes the robust path (which a far light in one block would send the other block
// to as well).
TEST(Specialisation, TwoBlocksPerWorkItemGiveTheBitsOfOneBlock) {
  Shader shader(test::context());
  for (Precision p : {Precision::Precise, Precision::Fast})
    for (int combo : {3, 5, 10}) {
      std::mt19937 rng(52 + combo);
      int materials = 0;
      const Scene scene = combination_scene(combo, rng, &materials, true, 0);
      SampleBuffer s = test::random_samples(rng, 517, materials);
      const std::size_t n = s.size();
      std::vector<float> one(3 * n, -1.0f), two(3 * n, -2.0f);
      ShadeOptions o;
      o.precision = p;
      o.shape = KernelShape::Vector;
      o.vector_width = 16;
      Outputs out;
      out.rgb = one;
      EXPECT_EQ(shader.shade(scene, s.view(), out, o).vector_width, 16u);
      o.vector_width = 32;
      out.rgb = two;
      EXPECT_EQ(shader.shade(scene, s.view(), out, o).vector_width, 32u);
      std::size_t differ = 0;
      for (std::size_t k = 0; k < 3 * n; ++k)
        differ += std::memcmp(&one[k], &two[k], sizeof(float)) != 0;
      EXPECT_EQ(differ, 0u) << "combination " << combo << " " << to_string(p);
    }
}

// A scene without lights: the generic kernel skips the samples' geometry then, as the specialised
// one does at compile time (kernels/samples.cl); the outputs (emission and the global ambient
// light, per material) must still be the same bits.
TEST(Specialisation, SpecialisedAndGenericKernelsGiveTheSameBitsWithoutLights) {
  for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast})
    for (KernelShape shape : {KernelShape::Vector, KernelShape::Scalar})
      for (bool half : {false, true}) {
        if (half && p == Precision::Reference) continue;
        for (int combo : {0, 4}) expect_identical(combo, {p, shape, half}, false);
      }
}

}  // namespace
}  // namespace clshade
