#include "clshade/shader.hpp"

#include <CL/cl_half.h>

#include <CL/opencl.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/opencl_interop.hpp"
#include "context_impl.hpp"
#include "cull.hpp"
#include "features.hpp"
#include "layout.h"
#include "parallel.hpp"
#include "program_cache.hpp"

namespace clshade {

// The kernels read these structs directly: sizes and offsets must match kernels/layout.h as
// OpenCL C lays it out (natural alignment, no packing).
static_assert(sizeof(clshade_light_f32) == 112, "light layout");
static_assert(offsetof(clshade_light_f32, dir_x) == 16, "light layout");
static_assert(offsetof(clshade_light_f32, att_q) == 64, "light layout");
static_assert(offsetof(clshade_light_f32, type) == 80, "light layout");
static_assert(sizeof(clshade_light_f64) == 192, "light layout");
static_assert(offsetof(clshade_light_f64, att_q) == 128, "light layout");
static_assert(offsetof(clshade_light_f64, type) == 160, "light layout");
static_assert(sizeof(clshade_material_f32) == 64, "material layout");
static_assert(offsetof(clshade_material_f32, emission_r) == 48, "material layout");
static_assert(sizeof(clshade_material_f64) == 128, "material layout");
static_assert(sizeof(clshade_frame_f32) == 32, "frame layout");
static_assert(sizeof(clshade_frame_f64) == 64, "frame layout");

namespace {

// Must match kernels/shade.cl.
constexpr unsigned kFlagBlinn = 1u, kFlagClamp = 2u, kFlagSpecular = 4u;

// cos(cutoff) for a cutoff in degrees, written as sin(90 - cutoff) so that it is exactly 0 at
// 90 degrees and exactly 1 at 0.
double cos_degrees(double degrees) { return std::sin((90.0 - degrees) * M_PI / 180.0); }

// Lights in `order` (SceneFeatures::light_order).
template <typename LightT, typename Real>
std::vector<LightT> pack_lights(const Scene& scene, const std::vector<std::size_t>& order) {
  std::vector<LightT> out;
  out.reserve(std::max<std::size_t>(1, scene.lights().size()));
  for (std::size_t index : order) {
    const Light& l = scene.lights()[index];
    LightT p{};
    p.pos_x = l.position[0];
    p.pos_y = l.position[1];
    p.pos_z = l.position[2];
    // Normalise in double, then round once to the kernel's type.
    const double dx = l.direction[0], dy = l.direction[1], dz = l.direction[2];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double sign = l.type == LightType::Directional ? -1.0 : 1.0;  // towards the light
    p.dir_x = static_cast<Real>(sign * dx / len);
    p.dir_y = static_cast<Real>(sign * dy / len);
    p.dir_z = static_cast<Real>(sign * dz / len);
    p.cos_cutoff = static_cast<Real>(cos_degrees(l.cutoff));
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
    p.type = l.type == LightType::Directional ? CLSHADE_LIGHT_DIRECTIONAL
             : l.type == LightType::Point     ? CLSHADE_LIGHT_POINT
                                              : CLSHADE_LIGHT_SPOT;
    p.has_cone = (l.type == LightType::Spot && l.cutoff != 180.0f) ? 1u : 0u;
    p.has_ambient = (l.ambient[0] > 0 || l.ambient[1] > 0 || l.ambient[2] > 0) ? 1u : 0u;
    if (l.type != LightType::Directional && l.range > 0.0f) {
      // 1 / R^2 in double, capped so that a tiny range never makes 0 * inf at d = 0.
      const double inv = 1.0 / (static_cast<double>(l.range) * l.range);
      p.inv_range2 =
          static_cast<Real>(std::min(inv, static_cast<double>(std::numeric_limits<Real>::max())));
      p.has_range = 1u;
    }
    out.push_back(p);
  }
  if (out.empty()) out.push_back(LightT{});  // OpenCL buffers cannot be empty
  return out;
}

template <typename MaterialT>
std::vector<MaterialT> pack_materials(const Scene& scene) {
  std::vector<MaterialT> out;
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
    p.shininess = m.shininess;
    out.push_back(p);
  }
  return out;
}

template <typename FrameT>
FrameT pack_frame(const Scene& scene) {
  FrameT f{};
  f.eye_x = scene.eye()[0];
  f.eye_y = scene.eye()[1];
  f.eye_z = scene.eye()[2];
  f.global_ambient_r = scene.ambient()[0];
  f.global_ambient_g = scene.ambient()[1];
  f.global_ambient_b = scene.ambient()[2];
  return f;
}

unsigned scene_flags(const Scene& scene) {
  unsigned flags = 0;
  if (scene.specular_model() == SpecularModel::Blinn) flags |= kFlagBlinn;
  if (scene.clamp()) flags |= kFlagClamp;
  for (const Material& m : scene.materials())
    if (m.specular[0] > 0 || m.specular[1] > 0 || m.specular[2] > 0) flags |= kFlagSpecular;
  return flags;
}

// How one shading call is laid out on the device.
struct Plan {
  Precision precision;
  bool vector_shape;
  unsigned width;  // samples per work-item of the vector kernel
  std::string options;
  std::size_t local_vector, local_scalar;
};

unsigned clamp_width(unsigned w) {
  for (unsigned c : {16u, 8u, 4u, 2u})
    if (w >= c) return c;
  return 1u;
}

Plan make_plan(const DeviceInfo& dev, const ShadeOptions& options, const SceneFeatures& features) {
  if (options.precision == Precision::Reference && !dev.has_fp64) {
    throw DeviceError("precision 'reference' needs double precision (cl_khr_fp64), which " +
                      dev.describe() + " does not support; use 'precise'");
  }
  if (options.half_storage && options.precision == Precision::Reference) {
    throw InputError("half storage combines with 'precise' or 'fast', not 'reference'");
  }
  if (options.vector_width != 0 && clamp_width(options.vector_width) != options.vector_width) {
    throw InputError("vector width " + std::to_string(options.vector_width) +
                     " is not one of 2, 4, 8, 16");
  }
  Plan plan;
  plan.precision = options.precision;
  plan.vector_shape =
      options.shape == KernelShape::Vector || (options.shape == KernelShape::Auto && !dev.is_gpu);
  unsigned w =
      options.vector_width
          ? options.vector_width
          : clamp_width(std::max(dev.preferred_vector_width_float, dev.native_vector_width_float));
  if (w < 4 && options.vector_width == 0) w = 4;
  // A double lane is twice as wide: keep the register width the same.
  if (plan.precision == Precision::Reference && options.vector_width == 0) w = std::max(2u, w / 2);
  plan.width = w;
  std::ostringstream os;
  os << "-cl-std=CL1.2 -DCLSHADE_PRECISION=" << static_cast<int>(plan.precision)
     << " -DCLSHADE_VECTOR_WIDTH=" << plan.width;
  // Denormals only arise from specular powers far below the output's resolution; flushing them
  // avoids the slow path on CPUs. The double reference keeps them.
  if (plan.precision != Precision::Reference) os << " -cl-denorms-are-zero";
  if (plan.precision == Precision::Fast) os << " -cl-mad-enable";
  if (options.half_storage) os << " -DCLSHADE_HALF_STORAGE";
  if (options.build_nonce) os << " -DCLSHADE_BUILD_NONCE=" << options.build_nonce;
  os << features.defines;
  plan.options = os.str();
  // Fixed local sizes: every distinct local size is a separate compile on some drivers.
  const std::size_t max_wg = std::max<std::size_t>(1, dev.max_work_group_size);
  // 64 work-items per group: fewer, larger groups cut the driver's per-group cost (on PoCL 3.1,
  // groups of 8 made a one-light shade of 4M samples about 1.9x slower).
  plan.local_vector = std::min<std::size_t>(64, max_wg);
  plan.local_scalar = std::min<std::size_t>(dev.is_gpu ? 128 : 64, max_wg);
  return plan;
}

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

struct RawSamples {
  std::size_t count = 0;
  cl_mem px, py, pz, nx, ny, nz, material_u32, material_u16, mask;
};

struct RawOutputs {
  cl_mem rgb, ambient, diffuse, specular;
};

// The scene as the kernels read it: uploaded once per shading call, whatever the chunking.
struct SceneArgs {
  cl::Buffer lights, materials;
  std::vector<unsigned char> frame;
  cl_uint light_count = 0, material_count = 0, flags = 0;
};

template <typename LightT, typename MaterialT, typename FrameT, typename Real>
void upload(Context::Impl& ctx, const Scene& scene, const std::vector<std::size_t>& order,
            SceneArgs& a) {
  auto l = pack_lights<LightT, Real>(scene, order);
  auto m = pack_materials<MaterialT>(scene);
  a.lights = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                        l.size() * sizeof(l[0]), l.data());
  a.materials = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           m.size() * sizeof(m[0]), m.data());
  FrameT f = pack_frame<FrameT>(scene);
  a.frame.resize(sizeof(f));
  std::memcpy(a.frame.data(), &f, sizeof(f));
}

SceneArgs upload_scene(Context::Impl& ctx, const Scene& scene, bool dbl,
                       const SceneFeatures& features) {
  SceneArgs a;
  if (dbl) {
    upload<clshade_light_f64, clshade_material_f64, clshade_frame_f64, double>(
        ctx, scene, features.light_order, a);
  } else {
    upload<clshade_light_f32, clshade_material_f32, clshade_frame_f32, float>(
        ctx, scene, features.light_order, a);
  }
  a.light_count = static_cast<cl_uint>(scene.lights().size());
  a.material_count = static_cast<cl_uint>(scene.materials().size());
  a.flags = scene_flags(scene);
  return a;
}

void set_mem(cl::Kernel& k, cl_uint i, cl_mem m) {
  cl_int err = clSetKernelArg(k(), i, sizeof(cl_mem), &m);
  if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg", err);
}

// Per-tile light lists on the device (culling); `base` is the chunk's first sample, `shift`
// log2 of the tile size. All null: every sample evaluates every light.
struct RawLists {
  cl_mem starts = nullptr, lights = nullptr;
  std::size_t base = 0;
  cl_uint shift = 0;
};

// Enqueues the vector kernel over the whole groups of W samples and the scalar kernel over the
// rest (or the scalar kernel over everything). Buffers start at sample `first`.
void enqueue_shading(Context::Impl& ctx, cl::Program& program, const Plan& plan,
                     const SceneArgs& scene, const RawSamples& in, const RawOutputs& out,
                     const RawLists& lists, std::vector<cl::Event>& events) {
  auto enqueue = [&](const char* name, std::size_t first, std::size_t count, std::size_t items,
                     std::size_t local) {
    cl::Kernel k(program, name);
    cl_uint i = 0;
    k.setArg(i++, static_cast<cl_ulong>(first));
    k.setArg(i++, static_cast<cl_ulong>(count));
    for (cl_mem m :
         {in.px, in.py, in.pz, in.nx, in.ny, in.nz, in.material_u32, in.material_u16, in.mask})
      set_mem(k, i++, m);
    k.setArg(i++, scene.material_count);
    k.setArg(i++, scene.materials);
    k.setArg(i++, scene.light_count);
    k.setArg(i++, scene.lights);
    cl_int err = clSetKernelArg(k(), i++, scene.frame.size(), scene.frame.data());
    if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg(frame)", err);
    k.setArg(i++, scene.flags);
    for (cl_mem m : {out.rgb, out.ambient, out.diffuse, out.specular}) set_mem(k, i++, m);
    set_mem(k, i++, lists.starts);
    set_mem(k, i++, lists.lights);
    k.setArg(i++, static_cast<cl_ulong>(lists.base));
    k.setArg(i++, lists.shift);
    events.emplace_back();
    ctx.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(round_up(items, local)),
                                   cl::NDRange(local), nullptr, &events.back());
  };
  std::size_t scalar_first = 0;
  if (plan.vector_shape) {
    const std::size_t groups = in.count / plan.width;
    if (groups > 0)
      enqueue("shade_samples_vector", 0, groups * plan.width, groups, plan.local_vector);
    scalar_first = groups * plan.width;
  }
  if (scalar_first < in.count) {
    const std::size_t n = in.count - scalar_first;
    enqueue("shade_samples_scalar", scalar_first, n, n, plan.local_scalar);
  }
}

// Device time of finished kernels: profiling when the queue has it, else the wall time since
// `t0` (adopted queues may lack profiling).
double kernel_seconds(const Context::Impl& ctx, std::vector<cl::Event>& events,
                      std::chrono::steady_clock::time_point t0) {
  cl::Event::waitForEvents(events);
  if (!ctx.profiling)
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double s = 0;
  for (auto& e : events) {
    s += 1e-9 * static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                    e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
  }
  return s;
}

bool finite3(const float v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// What validate_samples learnt about the samples.
struct SampleScan {
  std::size_t nonfinite = 0;
  std::vector<std::uint8_t> mask;  // non-empty: replaces Samples::mask (ShadeAsZero found some)
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // bounding box of the shaded positions
  bool any = false;
};

// Everything that can be wrong with host samples, checked before anything is written.
SampleScan validate_samples(const Scene& scene, const Samples& s, const Outputs& out,
                            const ShadeOptions& options) {
  SampleScan scan;
  const std::size_t n = s.positions.count;
  auto mismatch = [&](const char* what, std::size_t m) {
    throw InputError(std::string("sample arrays have mismatched lengths: positions ") +
                     std::to_string(n) + ", " + what + " " + std::to_string(m));
  };
  if (s.normals.count != n) mismatch("normals", s.normals.count);
  if (n == 0) return scan;
  if (s.positions.empty() || s.normals.empty()) throw InputError("positions or normals are null");
  if (s.material_u16 && s.material_u32)
    throw InputError("give either 16-bit or 32-bit material indices, not both");
  if (s.has_materials() && s.material_count != n) mismatch("material indices", s.material_count);
  if (s.mask && s.mask_count != n) mismatch("mask", s.mask_count);
  if (!out.rgb && !out.rgb_double) throw InputError("no output array (Outputs::rgb is null)");
  if (out.size < n) mismatch("outputs", out.size);

  const bool zero_bad = options.nonfinite == NonFinitePolicy::ShadeAsZero;
  const std::size_t materials = scene.materials().size();
  std::size_t first_bad = 0;
  std::string first_what;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.masked_out(i)) continue;  // background samples are never read for shading
    float p[3], nn[3];
    s.positions.get(i, p);
    s.normals.get(i, nn);
    if (!finite3(p) || !finite3(nn)) {
      if (scan.nonfinite++ == 0) {
        first_bad = i;
        std::ostringstream os;
        const float* v = finite3(p) ? nn : p;
        os << (finite3(p) ? "normal" : "position") << " (" << v[0] << ", " << v[1] << ", " << v[2]
           << ")";
        first_what = os.str();
      }
      if (zero_bad) {
        if (scan.mask.empty()) {
          scan.mask.assign(n, 1);
          if (s.mask) std::copy(s.mask, s.mask + n, scan.mask.begin());
        }
        scan.mask[i] = 0;
        continue;  // never shaded, so its material index does not matter
      }
    }
    const std::uint32_t m = s.material(i);
    if (m >= materials) {
      throw InputError("sample " + std::to_string(i) + ": material index " + std::to_string(m) +
                       " is beyond the scene's " + std::to_string(materials) + " materials");
    }
    if (finite3(p)) {
      for (int k = 0; k < 3; ++k) {
        scan.lo[k] = scan.any ? std::min<double>(scan.lo[k], p[k]) : p[k];
        scan.hi[k] = scan.any ? std::max<double>(scan.hi[k], p[k]) : p[k];
      }
      scan.any = true;
    }
  }
  if (scan.nonfinite && !zero_bad) {
    throw InputError(std::to_string(scan.nonfinite) +
                     " samples have non-finite positions or normals; the first is sample " +
                     std::to_string(first_bad) + " with " + first_what);
  }
  return scan;
}

// The scene with its eye and light positions moved by -origin, computed in double.
Scene rebased(const Scene& scene, const std::array<double, 3>& origin) {
  SceneDesc d = scene.desc();
  auto move = [&](Vec3& v) {
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(static_cast<double>(v[k]) - origin[k]);
  };
  move(d.eye);
  for (Light& l : d.lights) move(l.position);
  return Scene(std::move(d));
}

void check_precision_outputs(const ShadeOptions& options, const Outputs& out) {
  if (out.rgb_double && options.precision != Precision::Reference)
    throw InputError("Outputs::rgb_double needs precision 'reference'");
}

}  // namespace

Shader::Shader(Context& context) : context_(context) {}

namespace {

// Host-side staging of one chunk: the planar (and, with half storage, 16-bit) arrays the
// kernels read, kept alive until the chunk's commands have finished.
struct Chunk {
  std::size_t first = 0, count = 0;
  std::vector<float> planes[6];
  std::vector<cl_half> half_planes[6];
  cl::Buffer in[6], mat32, mat16, mask, out[4];
  std::vector<cl_half> half_out[4];
  std::vector<double> double_out[4];
};

cl_half to_half(float v) {
  // Saturate instead of overflowing to infinity (docs/NUMERICS.md).
  v = std::min(std::max(v, -65504.0f), 65504.0f);
  return cl_half_from_float(v, CL_HALF_RTE);
}

}  // namespace

double Shader::prepare(const Scene& scene, const ShadeOptions& options) {
  double seconds = 0;
  const Plan plan =
      make_plan(context_.impl().info, options, scene_features(scene, options.specialise));
  get_program(context_.impl(), "shade.cl", plan.options, &seconds);
  return seconds;
}

namespace {

unsigned cull_tile_size(const ShadeOptions& options) {
  return options.cull_tile_size ? options.cull_tile_size : 256u;
}

// Culling options that are wrong whatever the scene.
void check_cull_options(const ShadeOptions& options, std::size_t n) {
  const double t = options.cull_threshold;
  if (!std::isfinite(t))
    throw InputError("cull threshold " + std::to_string(t) +
                     " is not a finite number (a negative one turns culling off)");
  if (t < 0) return;
  const unsigned size = cull_tile_size(options);
  if (size < 16 || size > 4096 || (size & (size - 1)) != 0)
    throw InputError("cull tile size " + std::to_string(size) +
                     " is not a power of two in [16, 4096]");
  if (options.image_width > 0 && n % options.image_width != 0)
    throw InputError("image width " + std::to_string(options.image_width) +
                     " does not divide the " + std::to_string(n) + " samples");
}

// Culling can leave a light out only where some light is positional and, at T = 0, has a range.
bool culling_applies(const ShadeOptions& options, const Scene& scene) {
  if (!(options.cull_threshold >= 0)) return false;
  bool positional = false, ranged = false;
  for (const Light& l : scene.lights()) {
    if (l.type == LightType::Directional) continue;
    positional = true;
    ranged = ranged || l.range > 0.0f;
  }
  return positional && (options.cull_threshold > 0 || ranged);
}

// Shades `samples` (the whole call, or the tiled batch of a culled call) in chunks.
void dispatch(Context::Impl& ctx, cl::Program& program, const Plan& plan, const Scene& scene,
              const SceneFeatures& features, const Samples& samples, const Outputs& out,
              const ShadeOptions& options, bool rebase_samples, const std::array<double, 3>& origin,
              const TileLists* lists, unsigned tile_size, ShadeStats& stats,
              std::chrono::steady_clock::time_point t0) {
  const std::size_t n = samples.size();
  const bool dbl = plan.precision == Precision::Reference;
  const bool half = options.half_storage;
  const bool cpu = ctx.info.is_cpu;
  const SceneArgs scene_args = upload_scene(ctx, scene, dbl, features);
  cl::Buffer list_starts, list_lights;
  cl_uint tile_shift = 0;
  if (lists) {
    auto list_buffer = [&](const std::vector<std::uint32_t>& v) {
      return cl::Buffer(ctx.context,
                        CL_MEM_READ_ONLY | (cpu ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                        v.size() * sizeof(v[0]), const_cast<std::uint32_t*>(v.data()));
    };
    list_starts = list_buffer(lists->starts);
    list_lights = list_buffer(lists->lights);
    while ((1u << tile_shift) < tile_size) ++tile_shift;
  }
  float* user_out[4] = {out.rgb, out.ambient, out.diffuse, out.specular};
  bool wanted[4];
  for (int i = 0; i < 4; ++i) wanted[i] = user_out[i] || (i == 0 && out.rgb_double);

  // Chunk size: as many samples as the memory budget holds, a whole number of vector groups
  // so that every sample meets the same kernel as in a single dispatch.
  const std::size_t in_bytes = half ? 2 : 4, out_bytes = dbl ? 8 : half ? 2 : 4;
  std::size_t per_sample = 6 * in_bytes + (samples.material_u32 ? 4 : 0) +
                           (samples.material_u16 ? 2 : 0) + (samples.mask ? 1 : 0);
  for (bool w : wanted) per_sample += w ? 3 * out_bytes : 0;
  std::size_t budget = options.memory_budget_bytes
                           ? options.memory_budget_bytes
                           : std::max<std::size_t>(ctx.info.max_alloc_bytes / 4, 1 << 20);
  // Chunks hold whole tiles, so that tile t is samples [t * size, (t + 1) * size) everywhere.
  const std::size_t granule =
      std::max<std::size_t>(plan.width * plan.local_vector, lists ? tile_size : 1);
  std::size_t chunk = std::max<std::size_t>(budget / per_sample / granule, 1) * granule;
  chunk = std::min(chunk, n);

  // Planar float input straight from the caller on CPU devices: no copy at all.
  const bool direct_in = cpu && !half;
  // On CPU devices float32 results go straight into the caller's arrays (inputs are
  // validated first, so a rejected call still writes nothing).
  const bool direct_out = cpu && !dbl && !half;
  const Vec3Input* vecs[2] = {&samples.positions, &samples.normals};

  // With a single chunk (the usual case) device-side buffers are reused across calls.
  const bool single_chunk = chunk >= n;
  auto scratch = [&](int slot, std::size_t bytes, cl_mem_flags flags) {
    if (!single_chunk) return cl::Buffer(ctx.context, flags, bytes);
    auto it = ctx.scratch.find(slot);
    if (it == ctx.scratch.end() || it->second.getInfo<CL_MEM_SIZE>() < bytes ||
        it->second.getInfo<CL_MEM_FLAGS>() != flags) {
      ctx.scratch[slot] = cl::Buffer(ctx.context, flags, bytes);
    }
    return ctx.scratch[slot];
  };
  auto staged_input = [&](int slot, void* p, std::size_t bytes) {
    cl::Buffer b = scratch(slot, bytes, CL_MEM_READ_ONLY);
    ctx.queue.enqueueWriteBuffer(b, CL_FALSE, 0, bytes, p);  // the chunk keeps p alive
    return b;
  };
  auto read_only = [&](void* p, std::size_t bytes, bool host_ptr) {
    return cl::Buffer(ctx.context,
                      CL_MEM_READ_ONLY | (host_ptr ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                      bytes, p);
  };

  std::vector<Chunk> chunks;
  chunks.reserve((n + chunk - 1) / chunk);
  std::vector<cl::Event> events;
  for (std::size_t first = 0; first < n; first += chunk) {
    chunks.emplace_back();
    Chunk& c = chunks.back();
    c.first = first;
    c.count = std::min(chunk, n - first);
    const std::size_t m = c.count;
    // Staging happens on the host while the device works on the previous chunk.
    for (int a = 0; a < 2; ++a) {
      const Vec3Input& v = *vecs[a];
      const float* src[3] = {v.x, v.y, v.z};
      const bool rebase = a == 0 && rebase_samples;
      if (!v.is_planar() || half || rebase) {
        float xyz[3];
        for (int k = 0; k < 3; ++k) {
          if (half) c.half_planes[3 * a + k].resize(m);
          if (!v.is_planar() || rebase) c.planes[3 * a + k].resize(m);
        }
        for (std::size_t i = 0; i < m; ++i) {
          v.get(first + i, xyz);
          if (rebase)
            for (int k = 0; k < 3; ++k)
              xyz[k] = static_cast<float>(static_cast<double>(xyz[k]) - origin[k]);
          for (int k = 0; k < 3; ++k) {
            if (half) {
              c.half_planes[3 * a + k][i] = to_half(xyz[k]);
            } else {
              c.planes[3 * a + k][i] = xyz[k];
            }
          }
        }
      }
      for (int k = 0; k < 3; ++k) {
        const int p = 3 * a + k;
        if (half) {
          c.in[p] = staged_input(p, c.half_planes[p].data(), m * 2);
        } else if (v.is_planar() && !rebase) {
          c.in[p] = read_only(const_cast<float*>(src[k] + first), m * 4, direct_in);
        } else {
          c.in[p] = read_only(c.planes[p].data(), m * 4, cpu);
        }
      }
    }
    if (samples.material_u32)
      c.mat32 = read_only(const_cast<std::uint32_t*>(samples.material_u32 + first), m * 4, cpu);
    if (samples.material_u16)
      c.mat16 = read_only(const_cast<std::uint16_t*>(samples.material_u16 + first), m * 2, cpu);
    if (samples.mask) c.mask = read_only(const_cast<std::uint8_t*>(samples.mask + first), m, cpu);
    for (int i = 0; i < 4; ++i) {
      if (!wanted[i]) continue;
      if (direct_out) {
        c.out[i] = cl::Buffer(ctx.context, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR,
                              3 * m * sizeof(float), user_out[i] + 3 * first);
      } else {
        c.out[i] = scratch(8 + i, 3 * m * out_bytes, CL_MEM_WRITE_ONLY);
      }
    }
    RawSamples raw{m,         c.in[0](), c.in[1](), c.in[2](), c.in[3](),
                   c.in[4](), c.in[5](), c.mat32(), c.mat16(), c.mask()};
    RawOutputs raw_out{c.out[0](), c.out[1](), c.out[2](), c.out[3]()};
    const RawLists raw_lists{list_starts(), list_lights(), first, tile_shift};
    enqueue_shading(ctx, program, plan, scene_args, raw, raw_out, raw_lists, events);
    // Results come back after the kernels, in queue order, without blocking the host.
    for (int i = 0; i < 4; ++i) {
      if (!wanted[i] || direct_out) continue;
      void* dst;
      if (dbl) {
        c.double_out[i].resize(3 * m);
        dst = c.double_out[i].data();
      } else if (half) {
        c.half_out[i].resize(3 * m);
        dst = c.half_out[i].data();
      } else {
        dst = user_out[i] + 3 * first;
      }
      ctx.queue.enqueueReadBuffer(c.out[i], CL_FALSE, 0, 3 * m * out_bytes, dst);
    }
  }
  stats.kernel_seconds = kernel_seconds(ctx, events, t0);
  for (Chunk& c : chunks) {
    for (int i = 0; i < 4; ++i) {
      if (!wanted[i]) continue;
      if (direct_out) {
        // Mapping makes the device's writes visible in the host array (no copy on CPUs).
        void* p = ctx.queue.enqueueMapBuffer(c.out[i], CL_TRUE, CL_MAP_READ, 0,
                                             3 * c.count * sizeof(float));
        ctx.queue.enqueueUnmapMemObject(c.out[i], p);
      }
    }
  }
  ctx.queue.finish();
  for (Chunk& c : chunks) {
    const std::size_t base = 3 * c.first, len = 3 * c.count;
    for (int i = 0; i < 4; ++i) {
      if (!c.double_out[i].empty()) {
        if (i == 0 && out.rgb_double)
          std::copy(c.double_out[i].begin(), c.double_out[i].end(), out.rgb_double + base);
        if (user_out[i])
          for (std::size_t k = 0; k < len; ++k)
            user_out[i][base + k] = static_cast<float>(c.double_out[i][k]);
      }
      if (!c.half_out[i].empty())
        for (std::size_t k = 0; k < len; ++k)
          user_out[i][base + k] = cl_half_to_float(c.half_out[i][k]);
    }
  }
}

// The culled path: the shaded samples in tile order, one light list per tile, shading into
// staging arrays in that order, then scattered back. Masked-out and non-finite samples are not
// tiled at all; they get 0. Nothing reaches `out` before every kernel has finished.
void shade_culled(Context::Impl& ctx, cl::Program& program, const Plan& plan, const Scene& scene,
                  const SceneFeatures& features, const Samples& samples, const Outputs& out,
                  const ShadeOptions& options, bool rebase_samples,
                  const std::array<double, 3>& origin, const double lo[3], const double hi[3],
                  ShadeStats& stats, std::chrono::steady_clock::time_point t0) {
  const auto tc = std::chrono::steady_clock::now();
  const std::size_t n = samples.size();
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw InputError("light culling takes at most 2^32 - 1 samples per call");
  const unsigned tile_size = cull_tile_size(options);
  const std::vector<std::uint32_t> order =
      tile_order(samples, options.image_width, tile_size, lo, hi);
  const std::size_t m = order.size();

  // Planar copies in tile order, rebased in double when asked.
  std::vector<float> planes[6];
  for (auto& p : planes) p.resize(m);
  std::vector<std::uint32_t> materials;
  if (samples.has_materials()) materials.resize(m);
  const Vec3Input* vecs[2] = {&samples.positions, &samples.normals};
  for (int a = 0; a < 2; ++a) {
    const Vec3Input& v = *vecs[a];
    const bool rebase = a == 0 && rebase_samples;
    parallel_for(m, [&](std::size_t j0, std::size_t j1) {
      if (v.is_planar() && !rebase) {
        const float* src[3] = {v.x, v.y, v.z};
        for (int k = 0; k < 3; ++k) {
          float* dst = planes[3 * a + k].data();
          for (std::size_t j = j0; j < j1; ++j) dst[j] = src[k][order[j]];
        }
        return;
      }
      for (std::size_t j = j0; j < j1; ++j) {
        float xyz[3];
        v.get(order[j], xyz);
        for (int k = 0; k < 3; ++k)
          planes[3 * a + k][j] =
              rebase ? static_cast<float>(static_cast<double>(xyz[k]) - origin[k]) : xyz[k];
      }
    });
  }
  if (!materials.empty())
    for (std::size_t j = 0; j < m; ++j) materials[j] = samples.material(order[j]);
  // With half storage the kernels see half-rounded positions and normals: bound those, so that
  // the tiles' boxes and cones hold what is shaded (the rounding is the same the second time).
  if (options.half_storage)
    for (auto& plane : planes)
      for (float& v : plane) v = cl_half_to_float(to_half(v));
  const TiledSamples tiled{{planes[0].data(), planes[1].data(), planes[2].data()},
                           {planes[3].data(), planes[4].data(), planes[5].data()},
                           m};
  const TileLists lists = build_tile_lists(scene, features, tiled, tile_size,
                                           options.cull_threshold, options.cull_normal_cone);
  stats.cull_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
  stats.tiles = lists.tiles;
  stats.mean_lights = lists.mean_lights;
  stats.cull_bound = lists.max_dropped_bound;

  // Staging outputs in tile order.
  float* user_out[4] = {out.rgb, out.ambient, out.diffuse, out.specular};
  std::vector<float> staged[4];
  std::vector<double> staged_double;
  Outputs inner;
  inner.size = m;
  float** inner_out[4] = {&inner.rgb, &inner.ambient, &inner.diffuse, &inner.specular};
  for (int i = 0; i < 4; ++i) {
    if (!user_out[i] && !(i == 0 && out.rgb_double)) continue;
    staged[i].resize(3 * std::max<std::size_t>(m, 1));
    *inner_out[i] = staged[i].data();
  }
  if (out.rgb_double) {
    staged_double.resize(3 * std::max<std::size_t>(m, 1));
    inner.rgb_double = staged_double.data();
  }
  if (m > 0) {
    Samples tiled_samples;
    tiled_samples.positions =
        Vec3Input::planar(planes[0].data(), planes[1].data(), planes[2].data(), m);
    tiled_samples.normals =
        Vec3Input::planar(planes[3].data(), planes[4].data(), planes[5].data(), m);
    if (!materials.empty()) {
      tiled_samples.material_u32 = materials.data();
      tiled_samples.material_count = m;
    }
    dispatch(ctx, program, plan, scene, features, tiled_samples, inner, options, false, origin,
             &lists, tile_size, stats, t0);
  }

  // Scatter. Samples that were not tiled are 0.
  for (int i = 0; i < 4; ++i) {
    if (!user_out[i]) continue;
    if (m < n) std::fill(user_out[i], user_out[i] + 3 * n, 0.0f);
    float* dst = user_out[i];
    const float* src = staged[i].data();
    parallel_for(m, [&](std::size_t j0, std::size_t j1) {
      for (std::size_t j = j0; j < j1; ++j)
        for (int k = 0; k < 3; ++k) dst[3 * order[j] + k] = src[3 * j + k];
    });
  }
  if (out.rgb_double) {
    std::fill(out.rgb_double, out.rgb_double + 3 * n, 0.0);
    for (std::size_t j = 0; j < m; ++j)
      for (int k = 0; k < 3; ++k) out.rgb_double[3 * order[j] + k] = staged_double[3 * j + k];
  }
  if (out.lights) {
    std::fill(out.lights, out.lights + n, 0u);
    for (std::size_t j = 0; j < m; ++j) out.lights[order[j]] = lists.counts[j / tile_size];
  }
}

}  // namespace

ShadeStats Shader::shade(const Scene& scene_in, const Samples& samples_in, const Outputs& out,
                         const ShadeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_cull_options(options, samples_in.size());
  const SampleScan scan = validate_samples(scene_in, samples_in, out, options);
  check_precision_outputs(options, out);
  const std::size_t n = samples_in.size();
  Context::Impl& ctx = context_.impl();
  if (n == 0) return ShadeStats{};
  const SceneFeatures features = scene_features(scene_in, options.specialise);
  const Plan plan = make_plan(ctx.info, options, features);

  // Non-finite samples under ShadeAsZero join the mask.
  Samples samples = samples_in;
  if (!scan.mask.empty()) {
    samples.mask = scan.mask.data();
    samples.mask_count = n;
  }
  // Large coordinates: the scene, and with Auto the samples too, are rebased in double.
  std::array<double, 3> origin{0, 0, 0};
  bool rebase_samples = false;
  if (options.origin_mode == OriginMode::Given) origin = options.origin;
  if (options.origin_mode == OriginMode::Auto && scan.any) {
    for (int k = 0; k < 3; ++k) origin[k] = 0.5 * (scan.lo[k] + scan.hi[k]);
    rebase_samples = true;
  }
  const bool rebase_scene = origin[0] != 0 || origin[1] != 0 || origin[2] != 0;
  const Scene scene = rebase_scene ? rebased(scene_in, origin) : scene_in;

  ShadeStats stats;
  stats.nonfinite_samples = scan.nonfinite;
  stats.samples = n;
  stats.lights = scene.lights().size();
  stats.vector_width = plan.vector_shape ? plan.width : 1;
  stats.mean_lights = static_cast<double>(stats.lights);
  cl::Program& program = get_program(ctx, "shade.cl", plan.options, &stats.build_seconds);

  return cl_call([&] {
    if (!culling_applies(options, scene)) {
      dispatch(ctx, program, plan, scene, features, samples, out, options, rebase_samples, origin,
               nullptr, 0, stats, t0);
      if (out.lights) {
        for (std::size_t i = 0; i < n; ++i)
          out.lights[i] = samples.masked_out(i) ? 0u : static_cast<std::uint32_t>(stats.lights);
      }
    } else {
      shade_culled(ctx, program, plan, scene, features, samples, out, options, rebase_samples,
                   origin, scan.lo, scan.hi, stats, t0);
    }
    stats.total_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return stats;
  });
}

ShadeStats shade_device(Shader& shader, const Scene& scene, const DeviceSamples& samples,
                        const DeviceOutputs& out, const ShadeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (samples.count == 0) return ShadeStats{};
  if (!samples.px || !samples.py || !samples.pz || !samples.nx || !samples.ny || !samples.nz)
    throw InputError("shade_device: a position or normal buffer is null");
  if (!out.rgb) throw InputError("shade_device: the rgb output buffer is null");
  if (options.half_storage) throw InputError("shade_device: half storage takes host arrays");
  if (!(options.cull_threshold < 0))
    throw InputError("shade_device: light culling takes host arrays (Shader::shade)");
  Context::Impl& ctx = shader.context().impl();
  const SceneFeatures features = scene_features(scene, options.specialise);
  const Plan plan = make_plan(ctx.info, options, features);
  ShadeStats stats;
  stats.samples = samples.count;
  stats.lights = scene.lights().size();
  stats.vector_width = plan.vector_shape ? plan.width : 1;
  cl::Program& program = get_program(ctx, "shade.cl", plan.options, &stats.build_seconds);
  return cl_call([&] {
    const SceneArgs scene_args =
        upload_scene(ctx, scene, plan.precision == Precision::Reference, features);
    RawSamples raw{samples.count, samples.px, samples.py,           samples.pz, samples.nx,
                   samples.ny,    samples.nz, samples.material_u32, nullptr,    samples.mask};
    RawOutputs raw_out{out.rgb, out.ambient, out.diffuse, out.specular};
    std::vector<cl::Event> events;
    enqueue_shading(ctx, program, plan, scene_args, raw, raw_out, RawLists{}, events);
    stats.kernel_seconds = kernel_seconds(ctx, events, t0);
    stats.total_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return stats;
  });
}

const char* to_string(Precision precision) {
  switch (precision) {
    case Precision::Reference:
      return "reference";
    case Precision::Precise:
      return "precise";
    case Precision::Fast:
      return "fast";
  }
  return "?";
}

const char* to_string(KernelShape shape) {
  switch (shape) {
    case KernelShape::Auto:
      return "auto";
    case KernelShape::Vector:
      return "vector";
    case KernelShape::Scalar:
      return "scalar";
  }
  return "?";
}

Precision parse_precision(const std::string& name) {
  for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast})
    if (name == to_string(p)) return p;
  throw InputError("unknown precision '" + name + "' (use reference, precise or fast)");
}

KernelShape parse_kernel_shape(const std::string& name) {
  for (KernelShape s : {KernelShape::Auto, KernelShape::Vector, KernelShape::Scalar})
    if (name == to_string(s)) return s;
  throw InputError("unknown kernel shape '" + name + "' (use auto, vector or scalar)");
}

}  // namespace clshade
