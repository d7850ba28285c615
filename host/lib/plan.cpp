#include "plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clshade/errors.hpp"
#include "layout.h"
#include "power_fit.hpp"
#include "validate.hpp"

namespace clshade {

namespace {

bool specular(const Material& m) {
  return m.specular[0] > 0 || m.specular[1] > 0 || m.specular[2] > 0;
}

bool small_integer(float p) {
  return p <= static_cast<float>(CLSHADE_POW_MAX_INTEGER) && p == std::floor(p);
}

constexpr const char* kAttNames[] = {"CLSHADE_ATT_GENERAL", "CLSHADE_ATT_NONE",
                                     "CLSHADE_ATT_CONSTANT", "CLSHADE_ATT_LINEAR",
                                     "CLSHADE_ATT_QUADRATIC"};
constexpr const char* kSpecNames[] = {"CLSHADE_SPEC_NONE", "CLSHADE_SPEC_PHONG",
                                      "CLSHADE_SPEC_BLINN"};
constexpr const char* kPowNames[] = {"CLSHADE_POW_ANY", "CLSHADE_POW_INTEGER",
                                     "CLSHADE_POW_UNIFORM"};

// OpenCL C's widest vector type.
constexpr unsigned kMaxVectorLanes = 16;

unsigned valid_width(unsigned w) {
  for (unsigned c : {32u, 16u, 8u, 4u, 2u})
    if (w >= c) return c;
  return 1u;
}

}  // namespace

PowerModel power_model(const Scene& scene) {
  PowerModel p;
  bool any = false, integer = true;
  std::optional<float> common;
  bool same = true;
  for (const Material& m : scene.materials()) {
    if (!specular(m)) continue;
    any = true;
    integer = integer && small_integer(m.shininess);
    if (!common) common = m.shininess;
    same = same && *common == m.shininess;
  }
  if (!any) return p;  // CLSHADE_SPEC_NONE: no power anywhere
  p.spec = scene.specular_model() == SpecularModel::Blinn ? CLSHADE_SPEC_BLINN : CLSHADE_SPEC_PHONG;
  if (same) p.common_shininess = *common;
  if (integer && same) {
    p.pow_class = CLSHADE_POW_UNIFORM;
    p.uniform_shininess = static_cast<unsigned>(*common);
  } else {
    p.pow_class = integer ? CLSHADE_POW_INTEGER : CLSHADE_POW_ANY;
  }
  return p;
}

std::string KernelConfig::build_options() const {
  std::ostringstream os;
  // -w: the compiler's notes on wide vectors' calling convention are about functions that are
  // all inlined; a driver prints them to the user's terminal otherwise.
  os << "-cl-std=CL1.2 -w -DCLSHADE_PRECISION=" << static_cast<int>(precision)
     << " -DCLSHADE_LANES=" << std::min(lanes, kMaxVectorLanes);
  // Wider work-items are blocks of the widest vector type, interleaved in the light loop.
  if (lanes > kMaxVectorLanes) os << " -DCLSHADE_BLOCKS=" << lanes / kMaxVectorLanes;
  // Denormals arise only from specular powers and attenuations far below the output's
  // resolution; flushing them avoids the slow path on CPUs. The double reference keeps them.
  if (precision != Precision::Reference) os << " -cl-denorms-are-zero";
  if (precision == Precision::Fast) os << " -cl-mad-enable";
  if (half_storage) os << " -DCLSHADE_HALF_STORAGE";
  if (build_nonce) os << " -DCLSHADE_BUILD_NONCE=" << build_nonce;
  if (!specialised) return os.str();
  os << " -DCLSHADE_SPECIALISED -DCLSHADE_SPEC=" << kSpecNames[power.spec]
     << " -DCLSHADE_POW=" << kPowNames[power.pow_class];
  if (power.uniform_shininess) os << " -DCLSHADE_SHININESS=" << *power.uniform_shininess << "u";
  // The split power of a shared non-integer shininess: its integer part, squared in
  // straight-line code, and its fit's degree, the terms the kernel evaluates.
  if (power.pow_class == CLSHADE_POW_ANY && power.common_shininess) {
    const unsigned degree = power_fit_degree(power_fit(precision, *power.common_shininess));
    if (degree != 0)
      os << " -DCLSHADE_SPLIT_N=" << static_cast<unsigned>(*power.common_shininess)
         << "u -DCLSHADE_SPLIT_DEGREE=" << degree;
  }
  os << " -DCLSHADE_AMBIENT=" << (ambient ? 1 : 0) << " -DCLSHADE_GROUP_COUNT=" << groups.size()
     << "u -DCLSHADE_LIGHT_GROUPS(X)=";
  // X(group, kind, form, cone, ranged) for each group; no spaces (options split on them).
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const LightGroup& l = groups[g];
    os << "X(" << g << "u,"
       << (l.directional ? "CLSHADE_LIGHT_DIRECTIONAL" : "CLSHADE_LIGHT_POSITIONAL") << ","
       << kAttNames[static_cast<unsigned>(l.form)] << "," << (l.cone ? 1 : 0) << ","
       << (l.ranged ? 1 : 0) << ")";
  }
  return os.str();
}

KernelConfig KernelConfig::generic() const {
  KernelConfig c;
  c.precision = precision;
  c.lanes = lanes;
  c.half_storage = half_storage;
  // A build nonce is for timing the plain kernel's cold build; the shared kernels stay cached.
  return c;
}

const char* Plan::entry(KernelRole role) const {
  switch (role) {
    case KernelRole::Plain:
      return "shade.cl";
    case KernelRole::General:
      return "shade_general.cl";
    case KernelRole::Validate:
      return "validate_samples.cl";
  }
  return "shade.cl";
}

std::string Plan::options(KernelRole role) const {
  return role == KernelRole::Plain ? config.build_options() : config.generic().build_options();
}

KernelConfig kernel_config(const DeviceInfo& dev, const ShadeOptions& options, const Scene& scene,
                           const LightModel& lights) {
  KernelConfig c;
  c.precision = options.precision;
  c.half_storage = options.half_storage;
  c.build_nonce = options.build_nonce;
  const bool vector =
      options.shape == KernelShape::Vector || (options.shape == KernelShape::Auto && !dev.is_gpu);
  if (!vector) {
    c.lanes = 1;
  } else if (options.vector_width != 0) {
    c.lanes = options.vector_width;
  } else {
    // Two registers' worth of float lanes: 16 on AVX2, two blocks of 16 on AVX-512. A work-item
    // pays a fixed cost (its samples' geometry, the material, the store, the call) that more
    // samples share, and two independent chains per light keep the FMA units busy; measured in
    // docs/PERFORMANCE.md. A double lane is twice as wide, and the reference keeps one block.
    const unsigned native =
        std::max(dev.native_vector_width_float, dev.preferred_vector_width_float);
    c.lanes = valid_width(std::max(4u, 2 * native));
    if (c.precision == Precision::Reference)
      c.lanes = std::max(2u, std::min(c.lanes, kMaxVectorLanes) / 2);
    // A work-item's samples share one tile's light lists.
    if (options.cull_threshold >= 0) c.lanes = std::min(c.lanes, cull_tile_size(options));
  }
  if (options.specialise == Specialise::Never) return c;
  // No lights, no light loop to specialise: the generic kernel then skips the samples' geometry
  // as the specialised one does (kernels/samples.cl), and a build would not pay. Measured with
  // clshade-bench --specialisation (1M samples, PoCL 3.1, AVX2): with the skip, generic calls
  // of 3.4 to 4.0 ms against 2.9 to 3.0 ms specialised (two runs), so the 75 ms swap frame alone
  // takes 75 to 140 frames to pay back, and the build's core is taken from the frames meanwhile.
  // WhenReady builds nothing for such a scene; Always still does.
  if (options.specialise == Specialise::WhenReady && lights.lights.empty()) return c;
  c.specialised = true;
  c.power = power_model(scene);
  c.ambient = lights.any_ambient;
  c.groups = lights.groups;
  return c;
}

Plan make_plan(const DeviceInfo& dev, const ShadeOptions& options, const Scene& scene,
               const LightModel& lights) {
  if (options.precision == Precision::Reference && !dev.has_fp64) {
    throw DeviceError("precision 'reference' needs double precision (cl_khr_fp64), which " +
                      dev.describe() + " does not support; use 'precise'");
  }
  if (options.half_storage && options.precision == Precision::Reference) {
    throw InputError("half storage combines with 'precise' or 'fast', not 'reference'");
  }
  if (options.vector_width != 0 && valid_width(options.vector_width) != options.vector_width) {
    throw InputError("vector width " + std::to_string(options.vector_width) +
                     " is not one of 2, 4, 8, 16, 32");
  }
  if (options.cull_threshold >= 0 && options.vector_width > cull_tile_size(options)) {
    throw InputError("vector width " + std::to_string(options.vector_width) +
                     " is wider than the cull tile of " + std::to_string(cull_tile_size(options)) +
                     " samples; a work-item's samples share one tile: give a width of at most "
                     "the tile size, or 0");
  }
  Plan plan;
  plan.config = kernel_config(dev, options, scene, lights);
  // One fixed local size: every distinct local size is a separate compile on some drivers. 64
  // work-items per group: fewer, larger groups cut the driver's per-group cost (on PoCL 3.1,
  // groups of 8 made a one-light shade of 4M samples about 1.9x slower); GPUs get 128.
  const std::size_t max_wg = std::max<std::size_t>(1, dev.max_work_group_size);
  plan.local_size = std::min<std::size_t>(dev.is_gpu && plan.config.lanes == 1 ? 128 : 64, max_wg);
  return plan;
}

}  // namespace clshade
