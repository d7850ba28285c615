// The embedded demo geometry behind `clshade render` (clshade::io): a G-buffer computed
// analytically on the host (ray casts against spheres, a ground plane and two tessellated spheres).
#pragma once

#include "clshade/image_io.hpp"
#include "clshade/scene.hpp"

namespace clshade {

// Renders the demo geometry's G-buffer for a pinhole camera at `eye` looking at the middle of
// the geometry. Material indices refer to the embedded "default" scene's material table.
// Background pixels have mask 0.
GBuffer render_demo_gbuffer(int width, int height, const Vec3& eye);

}  // namespace clshade
