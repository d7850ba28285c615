// Scene -> kernel features: what a scene uses, as build options in one canonical form.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "clshade/scene.hpp"

namespace clshade {

struct SceneFeatures {
  // Build options (leading space, canonical: the same scene always gives the same string);
  // empty for the generic kernel.
  std::string defines;
  // The order in which lights go into the light buffer: grouped for the specialised kernel,
  // the scene's own order for the generic one.
  std::vector<std::size_t> light_order;
  // Where each light group starts in that order, and the end: group g is
  // [group_starts[g], group_starts[g + 1]). One group of every light for the generic kernel;
  // with no lights, one empty group.
  std::vector<std::size_t> group_starts;
};

// The features of `scene`; `specialise` false gives the generic kernel, whose only build
// options are the precision and shape.
SceneFeatures scene_features(const Scene& scene, bool specialise);

}  // namespace clshade
