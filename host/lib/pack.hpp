// Stage 3 of a shading call: the scene as the kernels read it (kernels/layout.h), computed once
// per call whatever the chunking. Every position is moved by -origin here, in double, and only
// then rounded to the kernel's type.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
#include "layout.h"
#include "light_model.hpp"
#include "plan.hpp"

namespace clshade {

struct PackedScene {
  bool double_precision = false;
  std::vector<unsigned char> lights;     // clshade_light_f32 or _f64, in LightModel order
  std::vector<unsigned char> materials;  // clshade_material_f32 or _f64
  std::vector<unsigned char> frame;      // clshade_frame_f32 or _f64
  // Everything of the dispatch struct but the per-dispatch count and tile base.
  clshade_dispatch dispatch{};
};

// `scene_origin` is subtracted from the eye and the lights; `device_origin` is what the kernel
// subtracts from the sample positions (the reference precision rebases them on the device, in
// double; the float precisions receive positions already rebased on the host and get 0).
PackedScene pack_scene(const Scene& scene, const LightModel& lights, Precision precision,
                       const std::array<double, 3>& scene_origin,
                       const std::array<double, 3>& device_origin);

}  // namespace clshade
