// render_demo_gbuffer and the embedded scenes it is shaded with.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "clshade/demo.hpp"
#include "clshade/errors.hpp"
#include "clshade/scene.hpp"

namespace {

// The demo's material indices for its tessellated spheres, as scenes/default.json names them.
constexpr std::uint32_t kFlatMaterial = 6;
constexpr std::uint32_t kSmoothMaterial = 7;
// The eye scenes/default.json uses; tests here need not depend on the JSON loader.
const clshade::Vec3 kEye{0.0f, 2.4f, 7.0f};
constexpr int kWidth = 320;
constexpr int kHeight = 240;

const clshade::GBuffer& demo() {
  static const clshade::GBuffer g = clshade::render_demo_gbuffer(kWidth, kHeight, kEye);
  return g;
}

std::size_t at(int x, int y) { return static_cast<std::size_t>(y) * kWidth + x; }

double angle_between(const clshade::SampleBuffer& s, std::size_t a, std::size_t b) {
  const double d = s.nx[a] * s.nx[b] + s.ny[a] * s.ny[b] + s.nz[a] * s.nz[b];
  return std::acos(std::clamp(d, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

// Cosine between the normal and the direction to the eye.
double facing(const clshade::SampleBuffer& s, std::size_t i) {
  const double vx = kEye[0] - s.px[i], vy = kEye[1] - s.py[i], vz = kEye[2] - s.pz[i];
  return (s.nx[i] * vx + s.ny[i] * vy + s.nz[i] * vz) / std::sqrt(vx * vx + vy * vy + vz * vz);
}

struct NeighbourStats {
  std::size_t pairs = 0;
  std::size_t identical = 0;  // bit-identical normals
  std::size_t distinct_normals = 0;
  double max_angle = 0.0;
};

// Horizontally and vertically adjacent pixels that both show `material`, away from its
// silhouette (where neighbouring pixels hit far-apart points whatever the normals).
NeighbourStats neighbour_stats(std::uint32_t material) {
  const auto& s = demo().samples;
  auto wanted = [&](std::size_t i) {
    return s.mask[i] && s.material[i] == material && facing(s, i) > 0.5;
  };
  NeighbourStats stats;
  std::set<std::tuple<float, float, float>> normals;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = at(x, y);
      if (!wanted(i)) continue;
      normals.insert({s.nx[i], s.ny[i], s.nz[i]});
      for (const std::size_t j :
           {x + 1 < kWidth ? at(x + 1, y) : i, y + 1 < kHeight ? at(x, y + 1) : i}) {
        if (j == i || !wanted(j)) continue;
        ++stats.pairs;
        if (s.nx[i] == s.nx[j] && s.ny[i] == s.ny[j] && s.nz[i] == s.nz[j]) ++stats.identical;
        stats.max_angle = std::max(stats.max_angle, angle_between(s, i, j));
      }
    }
  }
  stats.distinct_normals = normals.size();
  return stats;
}

TEST(DemoGBuffer, HasOneSampleOfEveryArrayPerPixel) {
  const clshade::GBuffer g = clshade::render_demo_gbuffer(37, 23, kEye);
  EXPECT_EQ(g.width, 37);
  EXPECT_EQ(g.height, 23);
  const std::size_t n = 37 * 23;
  const auto& s = g.samples;
  for (const auto* plane : {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz}) EXPECT_EQ(plane->size(), n);
  EXPECT_EQ(s.material.size(), n);
  EXPECT_EQ(s.mask.size(), n);
}

TEST(DemoGBuffer, CentreIsAHitAndTopCornersAreBackground) {
  const auto& s = demo().samples;
  EXPECT_EQ(s.mask[at(kWidth / 2, kHeight / 2)], 1);
  for (const std::size_t i : {at(0, 0), at(kWidth - 1, 0)}) {
    EXPECT_EQ(s.mask[i], 0);
    EXPECT_EQ(s.px[i], 0.0f);
    EXPECT_EQ(s.py[i], 0.0f);
    EXPECT_EQ(s.pz[i], 0.0f);
    EXPECT_EQ(s.nx[i], 0.0f);
    EXPECT_EQ(s.ny[i], 0.0f);
    EXPECT_EQ(s.nz[i], 0.0f);
  }
}

TEST(DemoGBuffer, RowZeroIsTheTopOfTheImage) {
  const auto& s = demo().samples;
  // The sky is above the horizon; the bottom row looks at the ground in front of the camera.
  EXPECT_EQ(s.mask[at(kWidth / 2, 0)], 0);
  const std::size_t bottom = at(kWidth / 2, kHeight - 1);
  ASSERT_EQ(s.mask[bottom], 1);
  EXPECT_NEAR(s.py[bottom], 0.0f, 1e-4f);
  EXPECT_EQ(s.ny[bottom], 1.0f);
  EXPECT_GT(s.pz[bottom], 0.0f);  // between the camera (z = 7) and the target (z = 0)
}

TEST(DemoGBuffer, HitsHaveUnitNormalsFacingTheCamera) {
  const auto& s = demo().samples;
  std::size_t hits = 0, smooth = 0, smooth_away = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mask[i]) continue;
    ++hits;
    const double len = std::sqrt(double(s.nx[i]) * s.nx[i] + double(s.ny[i]) * s.ny[i] +
                                 double(s.nz[i]) * s.nz[i]);
    ASSERT_NEAR(len, 1.0, 1e-5) << "sample " << i;
    if (s.material[i] == kSmoothMaterial) {
      // Interpolated normals may turn slightly away at the mesh's silhouette.
      ++smooth;
      smooth_away += facing(s, i) <= 0.0;
      continue;
    }
    ASSERT_GT(facing(s, i), 0.0) << "sample " << i << " faces away from the camera";
  }
  EXPECT_GT(hits, s.size() / 2);
  EXPECT_LT(hits, s.size());
  EXPECT_LT(smooth_away, smooth / 50);
}

TEST(DemoGBuffer, ShowsSeveralMaterialsAndBothTessellatedSpheres) {
  const auto& s = demo().samples;
  std::vector<std::size_t> count(16, 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mask[i]) continue;
    ASSERT_LT(s.material[i], count.size());
    ++count[s.material[i]];
  }
  for (std::uint32_t m = 0; m <= kSmoothMaterial; ++m) {
    EXPECT_GT(count[m], 100u) << "material " << m << " is hardly visible";
  }
  // Same radius, side by side: about the same area on screen.
  const double ratio = double(count[kFlatMaterial]) / double(count[kSmoothMaterial]);
  EXPECT_NEAR(ratio, 1.0, 0.1);
}

TEST(DemoGBuffer, FlatSphereNormalsArePiecewiseConstant) {
  const NeighbourStats flat = neighbour_stats(kFlatMaterial);
  ASSERT_GT(flat.pairs, 500u);
  // At most one normal per facet (12 x 8), and most neighbours share a facet.
  EXPECT_LE(flat.distinct_normals, 96u);
  EXPECT_GE(flat.distinct_normals, 10u);
  EXPECT_GT(flat.identical, flat.pairs * 3 / 4);
  // Crossing a facet edge turns the normal by a whole facet's angle (about 20 to 30 degrees).
  EXPECT_GT(flat.max_angle, 20.0);
}

TEST(DemoGBuffer, SmoothSphereNormalsVaryContinuously) {
  const NeighbourStats smooth = neighbour_stats(kSmoothMaterial);
  ASSERT_GT(smooth.pairs, 500u);
  EXPECT_GT(smooth.distinct_normals, smooth.pairs / 4);
  EXPECT_LT(smooth.identical, smooth.pairs / 20);
  // No jumps at facet edges: a pixel step turns the normal by a few degrees at most.
  EXPECT_LT(smooth.max_angle, 10.0);
}

TEST(DemoGBuffer, IsDeterministic) {
  const clshade::GBuffer again = clshade::render_demo_gbuffer(kWidth, kHeight, kEye);
  EXPECT_EQ(again.samples.px, demo().samples.px);
  EXPECT_EQ(again.samples.nz, demo().samples.nz);
  EXPECT_EQ(again.samples.material, demo().samples.material);
}

TEST(DemoGBuffer, RejectsEmptySizeAndEyeAtTheTarget) {
  EXPECT_THROW(clshade::render_demo_gbuffer(0, 10, kEye), clshade::InputError);
  EXPECT_THROW(clshade::render_demo_gbuffer(10, -1, kEye), clshade::InputError);
  EXPECT_THROW(clshade::render_demo_gbuffer(10, 10, {0.0f, 0.8f, 0.0f}), clshade::InputError);
}

TEST(DemoGBuffer, LooksStraightDownWithoutFailing) {
  const clshade::GBuffer g = clshade::render_demo_gbuffer(16, 16, {0.0f, 10.0f, 0.0f});
  // From 10 units up with a 45 degree view, the ground square fills the image.
  std::size_t hits = 0;
  for (std::size_t i = 0; i < g.samples.size(); ++i) hits += g.samples.mask[i];
  EXPECT_EQ(hits, g.samples.size());
}

TEST(EmbeddedScene, NamesIncludeDefault) {
  const std::vector<std::string> names = clshade::embedded_scene_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "default"), names.end());
}

TEST(EmbeddedScene, UnknownNameListsTheKnownNames) {
  try {
    clshade::embedded_scene("no-such-scene");
    FAIL() << "expected InputError";
  } catch (const clshade::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("no-such-scene"), std::string::npos) << message;
    EXPECT_NE(message.find("default"), std::string::npos) << message;
  }
}

TEST(EmbeddedScene, DefaultHasAllThreeLightTypesAndTheDemoMaterials) {
  const clshade::Scene scene = clshade::embedded_scene("default");
  std::set<clshade::LightType> types;
  for (const clshade::Light& light : scene.lights()) types.insert(light.type);
  EXPECT_EQ(types.count(clshade::LightType::Directional), 1u);
  EXPECT_EQ(types.count(clshade::LightType::Point), 1u);
  EXPECT_EQ(types.count(clshade::LightType::Spot), 1u);
  EXPECT_EQ(scene.eye(), kEye);

  // Every material index the demo G-buffer uses must exist, and the two spheres match.
  std::uint32_t max_material = 0;
  for (std::size_t i = 0; i < demo().samples.size(); ++i) {
    if (demo().samples.mask[i]) max_material = std::max(max_material, demo().samples.material[i]);
  }
  ASSERT_LT(max_material, scene.materials().size());
  EXPECT_EQ(scene.materials()[kFlatMaterial].name, "faceted_flat");
  EXPECT_EQ(scene.materials()[kSmoothMaterial].name, "faceted_smooth");
}

}  // namespace
