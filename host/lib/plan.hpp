// Stage 2 of a shading call: what program runs and how samples map to work-items. The kernel
// configuration is plain data; its build options string is the program's identity (the caches
// key on it), so the same scene features always give the same string.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
#include "light_model.hpp"

namespace clshade {

// How the materials' specular powers are evaluated: the specular model, and what every material
// with a specular colour has in common (kernels/layout.h, CLSHADE_SPEC_* and CLSHADE_POW_*).
struct PowerModel {
  unsigned spec = 0;       // CLSHADE_SPEC_*
  unsigned pow_class = 0;  // CLSHADE_POW_*
  // CLSHADE_POW_UNIFORM: the shininess every specular material has. Materials without a
  // specular colour are packed with it too (pack.cpp), so that no work-item's power path
  // depends on them.
  std::optional<unsigned> uniform_shininess;
  // The shininess every specular material has, integer or not; materials without a specular
  // colour are packed with it as well.
  std::optional<float> common_shininess;
};
PowerModel power_model(const Scene& scene);

struct KernelConfig {
  Precision precision = Precision::Precise;
  unsigned lanes = 1;  // samples per work-item; 1 is the scalar shape
  bool half_storage = false;
  unsigned build_nonce = 0;
  // Specialisation: the scene's light groups, specular model, power class and whether any light
  // has an ambient colour become compile-time constants. Light counts and values never do.
  bool specialised = false;
  PowerModel power;
  bool ambient = false;
  std::vector<LightGroup> groups;  // ranges unused: only kind, form, cone and range count

  // The options clBuildProgram gets, in one canonical order; a leading entry file decides the
  // rest of the program's identity (program_cache.hpp).
  std::string build_options() const;
  // The same configuration without the scene's features: what the general and validation
  // kernels are built with, whichever kernel shades the plain work-items.
  KernelConfig generic() const;
};

// The configuration of the generic or the specialised kernel for `scene`.
KernelConfig kernel_config(const DeviceInfo& device, const ShadeOptions& options,
                           const Scene& scene, const LightModel& lights);

// A call's kernels, each its own program: the plain kernel (specialised or generic), the general
// kernel for the work-items the plain one leaves, and the check of device samples.
enum class KernelRole { Plain, General, Validate };

struct Plan {
  KernelConfig config;
  // The entry file and the build options of a role's program.
  const char* entry(KernelRole role) const;
  std::string options(KernelRole role) const;
  std::size_t local_size = 64;  // work-items per work-group, the same for every dispatch
  // Samples per dispatch are a multiple of this, so that chunks and tiles never split a
  // work-item.
  std::size_t granule() const { return config.lanes * local_size; }
};

// Throws InputError or DeviceError for options the device or the call cannot take.
Plan make_plan(const DeviceInfo& device, const ShadeOptions& options, const Scene& scene,
               const LightModel& lights);

}  // namespace clshade
