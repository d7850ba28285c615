// build_light_lists (clshade/light_lists.hpp): the tiles and light lists of a culled shade(), on
// their own. They must be the very lists shade() builds, since tools time and inspect them in
// its place; and they must be checked like shade()'s input.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "clshade/clshade.hpp"
#include "test_support.hpp"

namespace clshade {
namespace {

// Point and spot lights with ranges a quarter of the sample cube: most tiles reach only some.
Scene ranged_scene(unsigned seed) {
  std::mt19937 rng(seed);
  test::SceneRecipe r;
  r.point = 5;
  r.spot = 3;
  SceneDesc d = test::random_scene(rng, r).desc();
  for (Light& l : d.lights)
    if (l.type != LightType::Directional) l.range = 0.5f;
  return Scene(d);
}

ShadeOptions culled(double threshold) {
  ShadeOptions o;
  o.cull_threshold = threshold;
  o.cull_tile_size = 64;
  // Positions as given: shade() then builds its lists from the same floats as build_light_lists.
  o.origin_mode = OriginMode::None;
  return o;
}

TEST(LightLists, AreTheListsACulledShadeBuilds) {
  const Scene scene = ranged_scene(3);
  std::mt19937 rng(5);
  const SampleBuffer s = test::random_samples(rng, 5000, 0);
  Context ctx;
  OutputBuffer out;
  out.resize(s.size());
  for (double threshold : {0.0, 0.05})
    for (bool half : {false, true}) {
      ShadeOptions o = culled(threshold);
      o.half_storage = half;
      const ShadeStats stats = Shader(ctx).shade(scene, s.view(), out.view(), o);
      const LightLists lists = build_light_lists(scene, s.view(), o);
      const std::string what = "T = " + std::to_string(threshold) + (half ? ", half" : "");
      EXPECT_EQ(lists.tiles, stats.tiles) << what;
      EXPECT_EQ(lists.mean_lights, stats.mean_lights) << what;
      EXPECT_EQ(lists.max_dropped_bound, stats.cull_bound) << what;
      // The ranges leave lights out: the lists are not every light everywhere.
      EXPECT_LT(lists.mean_lights, static_cast<double>(scene.lights().size()));
    }
}

TEST(LightLists, OrderCoversEveryShadedSampleOnceAndBoxesHoldTheirTiles) {
  const Scene scene = ranged_scene(7);
  std::mt19937 rng(11);
  SampleBuffer s = test::random_samples(rng, 3000, 0);
  s.mask.assign(s.size(), 1);
  for (std::size_t i = 0; i < s.mask.size(); i += 3) s.mask[i] = 0;
  const std::vector<std::uint8_t>& mask = s.mask;
  const Samples view = s.view();
  const LightLists lists = build_light_lists(scene, view, culled(0.0));
  const std::size_t shaded = static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
  ASSERT_EQ(lists.order.size(), shaded);
  const std::set<std::uint32_t> unique(lists.order.begin(), lists.order.end());
  EXPECT_EQ(unique.size(), shaded) << "a sample appears twice";
  for (std::uint32_t i : lists.order) ASSERT_EQ(mask[i], 1) << "masked-out sample " << i;
  ASSERT_EQ(lists.tiles, (shaded + lists.tile_size - 1) / lists.tile_size);
  ASSERT_EQ(lists.boxes.size(), 6 * lists.tiles);
  ASSERT_EQ(lists.counts.size(), lists.tiles);
  for (std::size_t j = 0; j < lists.order.size(); ++j) {
    const std::size_t t = j / lists.tile_size;
    float p[3];
    view.positions.get(lists.order[j], p);
    for (int k = 0; k < 3; ++k) {
      ASSERT_LE(lists.boxes[6 * t + k], p[k]);
      ASSERT_GE(lists.boxes[6 * t + 3 + k], p[k]);
    }
  }
}

TEST(LightLists, RejectWhatShadeRejects) {
  const Scene scene = ranged_scene(13);
  std::mt19937 rng(17);
  SampleBuffer s = test::random_samples(rng, 100, 0);
  EXPECT_THROW(build_light_lists(scene, s.view(), ShadeOptions{}), InputError)
      << "culling off (threshold < 0) has no lists";
  ShadeOptions bad_tile = culled(0.0);
  bad_tile.cull_tile_size = 100;
  EXPECT_THROW(build_light_lists(scene, s.view(), bad_tile), InputError);
  s.px[42] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(build_light_lists(scene, s.view(), culled(0.0)), InputError);
  // Under ShadeAsZero the non-finite sample is left out, as shade() leaves it unshaded.
  ShadeOptions as_zero = culled(0.0);
  as_zero.nonfinite = NonFinitePolicy::ShadeAsZero;
  const LightLists lists = build_light_lists(scene, s.view(), as_zero);
  EXPECT_EQ(lists.order.size(), 99u);
  EXPECT_EQ(std::count(lists.order.begin(), lists.order.end(), 42u), 0);
}

}  // namespace
}  // namespace clshade
