// What each light of a scene is, derived once per shading call and read by every stage that
// needs it: the kernel's build options (features), the packed device structs (pack), culling
// (cull) and the order lights take on the device.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "clshade/scene.hpp"

namespace clshade {

// Attenuation forms; the values are kernels/layout.h's CLSHADE_ATT_*.
enum class AttForm : unsigned { General = 0, None = 1, Constant = 2, Linear = 3, Quadratic = 4 };

// The form of (k_c, k_l, k_q): which terms are zero.
AttForm attenuation_form(const Vec3& k);

// cos(cutoff) for a cutoff in degrees, written as sin(90 - cutoff) so that it is exactly 0 at 90
// degrees and exactly 1 at 0.
double cos_degrees(double degrees);

struct DerivedLight {
  std::size_t scene_index = 0;  // in Scene::lights()
  bool directional = false;
  bool cone = false;     // has_cone(light)
  bool ranged = false;   // has_range(light)
  bool ambient = false;  // its own ambient colour is not zero
  AttForm form = AttForm::None;
  // Directional: the unit vector towards the light; spot: the unit cone axis; else 0. In double,
  // from the scene's float direction.
  std::array<double, 3> direction{0, 0, 0};
  double cos_cutoff = -1.0;  // spots with a cone
  // Lights with a range R: 1 / R^2 in double (a subnormal float range is a normal double).
  double inv_range2 = 0.0;
};

// Lights of one kind, attenuation form, cone and range: the kernel evaluates a group with those
// as compile-time constants (kernels/shade.cl).
struct LightGroup {
  bool directional = false;
  AttForm form = AttForm::None;
  bool cone = false, ranged = false;
  std::size_t begin = 0, end = 0;  // positions in LightModel::lights
};

struct LightModel {
  // Every light, in the order the device holds them: group by group (directional; then lights
  // without a cone, first without a range, by attenuation form; then the same with a cone),
  // and within a group in scene order. Every kernel sums the lights in this order, which is
  // what lets the specialised and the generic kernel compute the same bits.
  std::vector<DerivedLight> lights;
  std::vector<LightGroup> groups;  // non-empty groups in that order; none without lights
  bool any_ambient = false;        // some light has an ambient colour of its own
  bool any_positional = false;
  bool any_range = false;

  // groups[g].begin for every group, then the light count: the kernel's group_start.
  std::vector<std::size_t> group_starts() const;
};

LightModel derive_lights(const Scene& scene);

}  // namespace clshade
