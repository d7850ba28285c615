// The scene as the hand-written host peers consume it: floats, with what does not vary per
// sample worked out once (unit directions, cos of the cone), as a careful C++ programmer would.
#pragma once

#include <vector>

#include "clshade/scene.hpp"

namespace clshade::bench {

struct HostLight {
  LightType type;
  float pos[3];
  float dir[3];  // directional: unit vector towards the light; spot: unit cone axis
  float color[3];
  float ambient[3];
  float att_c, att_l, att_q;
  bool has_cone;
  float cos_cutoff;
  float exponent;
};

struct HostScene {
  float eye[3];
  float global_ambient[3];
  bool blinn;
  // The single material every sample uses (the bench scene has one).
  float ka[3], kd[3], ks[3], ke[3];
  float shininess;
  std::vector<HostLight> lights;
};

HostScene make_host_scene(const Scene& scene);

}  // namespace clshade::bench
