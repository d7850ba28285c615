#include "clshade/shader.hpp"

#include <CL/opencl.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <sstream>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/opencl_interop.hpp"
#include "context_impl.hpp"
#include "layout.h"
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

template <typename LightT, typename Real>
std::vector<LightT> pack_lights(const Scene& scene) {
  std::vector<LightT> out;
  out.reserve(std::max<std::size_t>(1, scene.lights().size()));
  for (const Light& l : scene.lights()) {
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

Plan make_plan(const DeviceInfo& dev, const ShadeOptions& options) {
  if (options.precision == Precision::Reference && !dev.has_fp64) {
    throw DeviceError("precision 'reference' needs double precision (cl_khr_fp64), which " +
                      dev.describe() + " does not support; use 'precise'");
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
  plan.options = os.str();
  // Fixed local sizes: every distinct local size is a separate compile on some drivers.
  const std::size_t max_wg = std::max<std::size_t>(1, dev.max_work_group_size);
  plan.local_vector = std::min<std::size_t>(dev.is_gpu ? 64 : 8, max_wg);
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

// Sets the arguments shared by both kernels and enqueues them; returns kernel seconds.
ShadeStats dispatch(Context::Impl& ctx, const Scene& scene, const RawSamples& in,
                    const RawOutputs& out, const ShadeOptions& options) {
  ShadeStats stats;
  stats.samples = in.count;
  stats.lights = scene.lights().size();
  if (in.count == 0) return stats;
  const Plan plan = make_plan(ctx.info, options);
  cl::Program& program = get_program(ctx, "shade.cl", plan.options, &stats.build_seconds);
  const bool dbl = plan.precision == Precision::Reference;

  return cl_call([&] {
    cl::Buffer lights, materials;
    std::vector<unsigned char> frame(dbl ? sizeof(clshade_frame_f64) : sizeof(clshade_frame_f32));
    if (dbl) {
      auto l = pack_lights<clshade_light_f64, double>(scene);
      auto m = pack_materials<clshade_material_f64>(scene);
      lights = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                          l.size() * sizeof(l[0]), l.data());
      materials = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             m.size() * sizeof(m[0]), m.data());
      auto f = pack_frame<clshade_frame_f64>(scene);
      std::memcpy(frame.data(), &f, sizeof(f));
    } else {
      auto l = pack_lights<clshade_light_f32, float>(scene);
      auto m = pack_materials<clshade_material_f32>(scene);
      lights = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                          l.size() * sizeof(l[0]), l.data());
      materials = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                             m.size() * sizeof(m[0]), m.data());
      auto f = pack_frame<clshade_frame_f32>(scene);
      std::memcpy(frame.data(), &f, sizeof(f));
    }
    const cl_uint light_count = static_cast<cl_uint>(scene.lights().size());
    const cl_uint material_count = static_cast<cl_uint>(scene.materials().size());
    const cl_uint flags = scene_flags(scene);

    auto set_args = [&](cl::Kernel& k, cl_ulong first, cl_ulong count) {
      cl_uint i = 0;
      k.setArg(i++, first);
      k.setArg(i++, count);
      for (cl_mem m :
           {in.px, in.py, in.pz, in.nx, in.ny, in.nz, in.material_u32, in.material_u16, in.mask}) {
        cl_int err = clSetKernelArg(k(), i++, sizeof(cl_mem), &m);
        if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg", err);
      }
      k.setArg(i++, material_count);
      k.setArg(i++, materials);
      k.setArg(i++, light_count);
      k.setArg(i++, lights);
      cl_int err = clSetKernelArg(k(), i++, frame.size(), frame.data());
      if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg(frame)", err);
      k.setArg(i++, flags);
      for (cl_mem m : {out.rgb, out.ambient, out.diffuse, out.specular}) {
        err = clSetKernelArg(k(), i++, sizeof(cl_mem), &m);
        if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg", err);
      }
    };

    std::vector<cl::Event> events;
    std::size_t scalar_first = 0;
    if (plan.vector_shape) {
      const std::size_t groups = in.count / plan.width;
      if (groups > 0) {
        cl::Kernel k(program, "shade_samples_vector");
        set_args(k, 0, groups * plan.width);
        events.emplace_back();
        ctx.queue.enqueueNDRangeKernel(k, cl::NullRange,
                                       cl::NDRange(round_up(groups, plan.local_vector)),
                                       cl::NDRange(plan.local_vector), nullptr, &events.back());
      }
      scalar_first = groups * plan.width;
      stats.vector_width = plan.width;
    }
    if (scalar_first < in.count) {
      cl::Kernel k(program, "shade_samples_scalar");
      const std::size_t n = in.count - scalar_first;
      set_args(k, scalar_first, n);
      events.emplace_back();
      ctx.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(round_up(n, plan.local_scalar)),
                                     cl::NDRange(plan.local_scalar), nullptr, &events.back());
    }
    auto t0 = std::chrono::steady_clock::now();
    cl::Event::waitForEvents(events);
    if (ctx.profiling) {
      for (auto& e : events) {
        stats.kernel_seconds +=
            1e-9 * static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                       e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
      }
    } else {
      stats.kernel_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return stats;
  });
}

bool finite3(const float v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Everything that can be wrong with host samples, checked before anything is written.
void validate_samples(const Scene& scene, const Samples& s, const Outputs& out) {
  const std::size_t n = s.positions.count;
  auto mismatch = [&](const char* what, std::size_t m) {
    throw InputError(std::string("sample arrays have mismatched lengths: positions ") +
                     std::to_string(n) + ", " + what + " " + std::to_string(m));
  };
  if (s.normals.count != n) mismatch("normals", s.normals.count);
  if (n == 0) return;
  if (s.positions.empty() || s.normals.empty()) throw InputError("positions or normals are null");
  if (s.material_u16 && s.material_u32)
    throw InputError("give either 16-bit or 32-bit material indices, not both");
  if (s.has_materials() && s.material_count != n) mismatch("material indices", s.material_count);
  if (s.mask && s.mask_count != n) mismatch("mask", s.mask_count);
  if (!out.rgb && !out.rgb_double) throw InputError("no output array (Outputs::rgb is null)");
  if (out.size < n) mismatch("outputs", out.size);

  const std::size_t materials = scene.materials().size();
  std::size_t bad = 0, first_bad = 0;
  std::string first_what;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.masked_out(i)) continue;  // background samples are never read for shading
    const std::uint32_t m = s.material(i);
    if (m >= materials) {
      throw InputError("sample " + std::to_string(i) + ": material index " + std::to_string(m) +
                       " is beyond the scene's " + std::to_string(materials) + " materials");
    }
    float p[3], nn[3];
    s.positions.get(i, p);
    s.normals.get(i, nn);
    if (!finite3(p) || !finite3(nn)) {
      if (bad++ == 0) {
        first_bad = i;
        std::ostringstream os;
        const float* v = finite3(p) ? nn : p;
        os << (finite3(p) ? "normal" : "position") << " (" << v[0] << ", " << v[1] << ", " << v[2]
           << ")";
        first_what = os.str();
      }
    }
  }
  if (bad) {
    throw InputError(std::to_string(bad) +
                     " samples have non-finite positions or normals; the first is sample " +
                     std::to_string(first_bad) + " with " + first_what);
  }
}

void check_precision_outputs(const ShadeOptions& options, const Outputs& out) {
  if (out.rgb_double && options.precision != Precision::Reference)
    throw InputError("Outputs::rgb_double needs precision 'reference'");
}

}  // namespace

Shader::Shader(Context& context) : context_(context) {}

ShadeStats Shader::shade(const Scene& scene, const Samples& samples, const Outputs& out,
                         const ShadeOptions& options) {
  auto t0 = std::chrono::steady_clock::now();
  validate_samples(scene, samples, out);
  check_precision_outputs(options, out);
  const std::size_t n = samples.size();
  Context::Impl& ctx = context_.impl();
  if (n == 0) return ShadeStats{};
  (void)make_plan(ctx.info, options);  // reject an impossible precision before any allocation

  return cl_call([&] {
    const bool zero_copy = ctx.info.is_cpu;
    const bool dbl = options.precision == Precision::Reference;
    // Planar float arrays are what the kernels read; interleaved input is transposed once.
    std::vector<float> staged[6];
    const float* planes[6];
    const Vec3Input* inputs[2] = {&samples.positions, &samples.normals};
    for (int a = 0; a < 2; ++a) {
      const Vec3Input& v = *inputs[a];
      if (v.is_planar()) {
        planes[3 * a + 0] = v.x;
        planes[3 * a + 1] = v.y;
        planes[3 * a + 2] = v.z;
      } else {
        for (int c = 0; c < 3; ++c) staged[3 * a + c].resize(n);
        float xyz[3];
        for (std::size_t i = 0; i < n; ++i) {
          v.get(i, xyz);
          for (int c = 0; c < 3; ++c) staged[3 * a + c][i] = xyz[c];
        }
        for (int c = 0; c < 3; ++c) planes[3 * a + c] = staged[3 * a + c].data();
      }
    }
    // On CPU devices the kernels read the host arrays in place.
    auto input_buffer = [&](const void* p, std::size_t bytes) {
      cl_mem_flags flags =
          CL_MEM_READ_ONLY | (zero_copy ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR);
      return cl::Buffer(ctx.context, flags, bytes, const_cast<void*>(p));
    };
    cl::Buffer in_buffers[6];
    for (int i = 0; i < 6; ++i) in_buffers[i] = input_buffer(planes[i], n * sizeof(float));
    cl::Buffer mat32, mat16, mask;
    if (samples.material_u32) mat32 = input_buffer(samples.material_u32, n * 4);
    if (samples.material_u16) mat16 = input_buffer(samples.material_u16, n * 2);
    if (samples.mask) mask = input_buffer(samples.mask, n);

    const std::size_t real_bytes = dbl ? sizeof(double) : sizeof(float);
    float* user_out[4] = {out.rgb, out.ambient, out.diffuse, out.specular};
    cl::Buffer out_buffers[4];
    for (int i = 0; i < 4; ++i) {
      if (!user_out[i] && !(i == 0 && out.rgb_double)) continue;
      out_buffers[i] = cl::Buffer(ctx.context, CL_MEM_WRITE_ONLY, 3 * n * real_bytes);
    }

    RawSamples raw{n,
                   in_buffers[0](),
                   in_buffers[1](),
                   in_buffers[2](),
                   in_buffers[3](),
                   in_buffers[4](),
                   in_buffers[5](),
                   mat32(),
                   mat16(),
                   mask()};
    RawOutputs raw_out{out_buffers[0](), out_buffers[1](), out_buffers[2](), out_buffers[3]()};
    ShadeStats stats = dispatch(ctx, scene, raw, raw_out, options);

    // Read back only after every kernel succeeded.
    std::vector<double> tmp;
    for (int i = 0; i < 4; ++i) {
      if (!out_buffers[i]()) continue;
      if (!dbl) {
        ctx.queue.enqueueReadBuffer(out_buffers[i], CL_TRUE, 0, 3 * n * sizeof(float), user_out[i]);
        continue;
      }
      tmp.resize(3 * n);
      ctx.queue.enqueueReadBuffer(out_buffers[i], CL_TRUE, 0, 3 * n * sizeof(double), tmp.data());
      if (i == 0 && out.rgb_double) std::copy(tmp.begin(), tmp.end(), out.rgb_double);
      if (user_out[i])
        for (std::size_t k = 0; k < 3 * n; ++k) user_out[i][k] = static_cast<float>(tmp[k]);
    }
    stats.total_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return stats;
  });
}

ShadeStats shade_device(Shader& shader, const Scene& scene, const DeviceSamples& samples,
                        const DeviceOutputs& out, const ShadeOptions& options) {
  auto t0 = std::chrono::steady_clock::now();
  if (samples.count == 0) return ShadeStats{};
  if (!samples.px || !samples.py || !samples.pz || !samples.nx || !samples.ny || !samples.nz)
    throw InputError("shade_device: a position or normal buffer is null");
  if (!out.rgb) throw InputError("shade_device: the rgb output buffer is null");
  RawSamples raw{samples.count, samples.px, samples.py,           samples.pz, samples.nx,
                 samples.ny,    samples.nz, samples.material_u32, nullptr,    samples.mask};
  RawOutputs raw_out{out.rgb, out.ambient, out.diffuse, out.specular};
  ShadeStats stats = dispatch(shader.context().impl(), scene, raw, raw_out, options);
  stats.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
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
