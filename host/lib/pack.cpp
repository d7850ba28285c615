#include "pack.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "clshade/errors.hpp"
#include "power_fit.hpp"

namespace clshade {

// The kernels read these structs directly: sizes and offsets must match kernels/layout.h as
// OpenCL C lays it out (natural alignment, no packing).
static_assert(sizeof(clshade_light_f32) == 112, "light layout");
static_assert(offsetof(clshade_light_f32, dir_x) == 16, "light layout");
static_assert(offsetof(clshade_light_f32, att_q) == 64, "light layout");
static_assert(offsetof(clshade_light_f32, kind) == 80, "light layout");
static_assert(sizeof(clshade_light_f64) == 192, "light layout");
static_assert(offsetof(clshade_light_f64, att_q) == 128, "light layout");
static_assert(offsetof(clshade_light_f64, kind) == 160, "light layout");
static_assert(sizeof(clshade_material_f32) == 80, "material layout");
static_assert(offsetof(clshade_material_f32, emission_r) == 48, "material layout");
static_assert(offsetof(clshade_material_f32, pow_fit_c1) == 28, "material layout");
static_assert(offsetof(clshade_material_f32, pow_fit_c4) == 64, "material layout");
static_assert(sizeof(clshade_material_f64) == 160, "material layout");
static_assert(sizeof(clshade_frame_f32) == 48, "frame layout");
static_assert(offsetof(clshade_frame_f32, origin_x) == 32, "frame layout");
static_assert(sizeof(clshade_frame_f64) == 96, "frame layout");
static_assert(sizeof(clshade_dispatch) == 144, "dispatch layout");
static_assert(offsetof(clshade_dispatch, material_count) == 16, "dispatch layout");
static_assert(offsetof(clshade_dispatch, tile_shift) == 32, "dispatch layout");
static_assert(offsetof(clshade_dispatch, group_start) == 48, "dispatch layout");

namespace {

template <typename T>
void append(std::vector<unsigned char>& bytes, const T& value) {
  const std::size_t at = bytes.size();
  bytes.resize(at + sizeof(T));
  std::memcpy(bytes.data() + at, &value, sizeof(T));
}

template <typename LightT, typename Real>
std::vector<unsigned char> pack_lights(const Scene& scene, const LightModel& model,
                                       const std::array<double, 3>& origin) {
  std::vector<unsigned char> out;
  for (const DerivedLight& d : model.lights) {
    const Light& l = scene.lights()[d.scene_index];
    LightT p{};
    p.pos_x = static_cast<Real>(static_cast<double>(l.position[0]) - origin[0]);
    p.pos_y = static_cast<Real>(static_cast<double>(l.position[1]) - origin[1]);
    p.pos_z = static_cast<Real>(static_cast<double>(l.position[2]) - origin[2]);
    p.dir_x = static_cast<Real>(d.direction[0]);
    p.dir_y = static_cast<Real>(d.direction[1]);
    p.dir_z = static_cast<Real>(d.direction[2]);
    p.cos_cutoff = static_cast<Real>(d.cos_cutoff);
    p.spot_exponent = l.exponent;
    p.color_r = l.color[0];
    p.color_g = l.color[1];
    p.color_b = l.color[2];
    p.ambient_r = l.ambient[0];
    p.ambient_g = l.ambient[1];
    p.ambient_b = l.ambient[2];
    p.att_c = l.attenuation[0];
    p.att_l = l.attenuation[1];
    p.att_q = l.attenuation[2];
    // Capped, so that a tiny range never makes 0 * inf at d = 0.
    p.inv_range2 = static_cast<Real>(
        std::min(d.inv_range2, static_cast<double>(std::numeric_limits<Real>::max())));
    p.kind = d.directional ? CLSHADE_LIGHT_DIRECTIONAL : CLSHADE_LIGHT_POSITIONAL;
    p.form = static_cast<clshade_u32>(d.form);
    p.has_cone = d.cone ? 1u : 0u;
    p.has_ambient = d.ambient ? 1u : 0u;
    p.has_range = d.ranged ? 1u : 0u;
    append(out, p);
  }
  if (out.empty()) append(out, LightT{});  // OpenCL buffers cannot be empty
  return out;
}

template <typename MaterialT>
std::vector<unsigned char> pack_materials(const Scene& scene, const PowerModel& power,
                                          Precision precision) {
  std::vector<unsigned char> out;
  for (const Material& m : scene.materials()) {
    MaterialT p{};
    p.ambient_r = m.ambient[0];
    p.ambient_g = m.ambient[1];
    p.ambient_b = m.ambient[2];
    p.diffuse_r = m.diffuse[0];
    p.diffuse_g = m.diffuse[1];
    p.diffuse_b = m.diffuse[2];
    p.specular_r = m.specular[0];
    p.specular_g = m.specular[1];
    p.specular_b = m.specular[2];
    p.emission_r = m.emission[0];
    p.emission_g = m.emission[1];
    p.emission_b = m.emission[2];
    const bool has_specular = m.specular[0] > 0 || m.specular[1] > 0 || m.specular[2] > 0;
    // A material without a specular colour multiplies its power by 0: give it the shininess
    // the others share, so that it never sends a work-item down another power path.
    p.shininess = (!has_specular && power.common_shininess) ? *power.common_shininess : m.shininess;
    const PowerFit c = power_fit(precision, static_cast<float>(p.shininess));
    p.pow_fit_c1 = c[0];
    p.pow_fit_c2 = c[1];
    p.pow_fit_c3 = c[2];
    p.pow_fit_c4 = c[3];
    p.pow_fit_c5 = c[4];
    append(out, p);
  }
  return out;
}

template <typename FrameT>
std::vector<unsigned char> pack_frame(const Scene& scene, const std::array<double, 3>& origin,
                                      const std::array<double, 3>& device_origin) {
  FrameT f{};
  f.eye_x = static_cast<decltype(f.eye_x)>(static_cast<double>(scene.eye()[0]) - origin[0]);
  f.eye_y = static_cast<decltype(f.eye_y)>(static_cast<double>(scene.eye()[1]) - origin[1]);
  f.eye_z = static_cast<decltype(f.eye_z)>(static_cast<double>(scene.eye()[2]) - origin[2]);
  f.global_ambient_r = scene.ambient()[0];
  f.global_ambient_g = scene.ambient()[1];
  f.global_ambient_b = scene.ambient()[2];
  f.origin_x = static_cast<decltype(f.origin_x)>(device_origin[0]);
  f.origin_y = static_cast<decltype(f.origin_y)>(device_origin[1]);
  f.origin_z = static_cast<decltype(f.origin_z)>(device_origin[2]);
  std::vector<unsigned char> out;
  append(out, f);
  return out;
}

}  // namespace

PackedScene pack_scene(const Scene& scene, const LightModel& lights, Precision precision,
                       const std::array<double, 3>& scene_origin,
                       const std::array<double, 3>& device_origin) {
  PackedScene p;
  p.double_precision = precision == Precision::Reference;
  const PowerModel power = power_model(scene);
  if (p.double_precision) {
    p.lights = pack_lights<clshade_light_f64, double>(scene, lights, scene_origin);
    p.materials = pack_materials<clshade_material_f64>(scene, power, precision);
    p.frame = pack_frame<clshade_frame_f64>(scene, scene_origin, device_origin);
  } else {
    p.lights = pack_lights<clshade_light_f32, float>(scene, lights, scene_origin);
    p.materials = pack_materials<clshade_material_f32>(scene, power, precision);
    p.frame = pack_frame<clshade_frame_f32>(scene, scene_origin, device_origin);
  }
  clshade_dispatch& d = p.dispatch;
  d.material_count = static_cast<clshade_u32>(scene.materials().size());
  d.light_count = static_cast<clshade_u32>(lights.lights.size());
  if (scene.clamp()) d.flags |= CLSHADE_FLAG_CLAMP;
  if (power.spec != CLSHADE_SPEC_NONE) d.flags |= CLSHADE_FLAG_SPECULAR;
  if (power.spec == CLSHADE_SPEC_BLINN) d.flags |= CLSHADE_FLAG_BLINN;
  if (lights.any_ambient) d.flags |= CLSHADE_FLAG_AMBIENT;
  const std::vector<std::size_t> starts = lights.group_starts();
  if (starts.size() > CLSHADE_MAX_GROUPS + 1u) throw Error("more light groups than the kernel has");
  d.group_count = static_cast<clshade_u32>(starts.size() - 1);
  for (std::size_t g = 0; g < starts.size(); ++g)
    d.group_start[g] = static_cast<clshade_u32>(starts[g]);
  return p;
}

}  // namespace clshade
