// A shading call as its stages: validate (validate.cpp), plan (plan.cpp), pack (pack.cpp),
// stage and dispatch (shade_path.cpp, stage.cpp, dispatch.cpp), with culling as a wrapper
// around the plain path (cull_path.cpp). docs/ARCHITECTURE.md describes each.
#include "clshade/shader.hpp"

#include <chrono>

#include "clshade/errors.hpp"
#include "clshade/opencl_interop.hpp"
#include "context_impl.hpp"
#include "cull_path.hpp"
#include "dispatch.hpp"
#include "light_model.hpp"
#include "pack.hpp"
#include "plan.hpp"
#include "program_cache.hpp"
#include "shade_path.hpp"
#include "validate.hpp"

namespace clshade {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Where positions are measured from (OriginMode): the scene moves by -scene, and the kernel
// subtracts `device` from the positions it is given.
struct Origins {
  std::array<double, 3> scene{0, 0, 0};
  std::array<double, 3> device{0, 0, 0};
  bool host_rebase = false;  // float positions rebased on the host before staging
};

Origins origins(const ShadeOptions& options, const SampleScan& scan) {
  Origins o;
  if (options.origin_mode == OriginMode::Given) o.scene = options.origin;
  if (options.origin_mode == OriginMode::Auto && scan.any) {
    for (int k = 0; k < 3; ++k) o.scene[k] = 0.5 * (scan.lo[k] + scan.hi[k]);
    // The reference precision subtracts the origin in double on the device, so that its result
    // is within its bound of the model on the positions as given; the float precisions get
    // positions rebased in double and rounded once, on the host.
    if (options.precision == Precision::Reference)
      o.device = o.scene;
    else
      o.host_rebase = true;
  }
  return o;
}

// The scene moved by -origin, in the frame of host-rebased (or given relative) positions: what
// culling bounds against the tiled samples.
Scene moved(const Scene& scene, const std::array<double, 3>& origin) {
  SceneDesc d = scene.desc();
  auto move = [&](Vec3& v) {
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(static_cast<double>(v[k]) - origin[k]);
  };
  move(d.eye);
  for (Light& l : d.lights) move(l.position);
  return Scene(std::move(d));
}

ShadeStats base_stats(const Plan& plan, std::size_t samples, std::size_t lights) {
  ShadeStats stats;
  stats.samples = samples;
  stats.lights = lights;
  stats.vector_width = plan.config.lanes;
  stats.mean_lights = static_cast<double>(lights);
  return stats;
}

}  // namespace

Shader::Shader(Context& context) : context_(context) {}

double Shader::prepare(const Scene& scene, const ShadeOptions& options) {
  Context::Impl& ctx = context_.impl();
  const Plan plan = make_plan(ctx.info, options, scene, derive_lights(scene));
  double seconds = 0;
  cl::Program& program = get_program(ctx, "shade.cl", plan.config.build_options(), &seconds);
  shading_kernels(ctx, program);
  return seconds;
}

ShadeStats Shader::shade(const Scene& scene, const Samples& samples, const Outputs& out,
                         const ShadeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = samples.size();
  check_options(options, out, n);
  const bool want_box = options.origin_mode == OriginMode::Auto || options.cull_threshold >= 0;
  const SampleScan scan = validate_samples(scene, samples, out, options, want_box);
  if (n == 0) return ShadeStats{};
  Context::Impl& ctx = context_.impl();

  const LightModel lights = derive_lights(scene);
  const Plan plan = make_plan(ctx.info, options, scene, lights);
  const Origins origin = origins(options, scan);
  const PackedScene packed =
      pack_scene(scene, lights, options.precision, origin.scene, origin.device);

  ShadeStats stats = base_stats(plan, n, lights.lights.size());
  stats.nonfinite_samples = scan.nonfinite;
  cl::Program& program =
      get_program(ctx, "shade.cl", plan.config.build_options(), &stats.build_seconds);
  ShadingKernels& kernels = shading_kernels(ctx, program);
  const SceneBuffers buffers = upload_scene(ctx, packed);
  const PlainCall call{ctx, plan, kernels, packed, buffers, options.memory_budget_bytes};
  const std::uint8_t* mask = scan.mask.empty() ? nullptr : scan.mask.data();
  StageOutputs staged_out;
  staged_out.rgb = out.rgb;
  staged_out.ambient = out.ambient;
  staged_out.diffuse = out.diffuse;
  staged_out.specular = out.specular;
  staged_out.rgb_double = out.rgb_double;

  std::optional<double> kernel_time;
  if (!culling_applies(options, lights)) {
    StageInputs in;
    in.samples = &samples;
    in.mask = mask;
    in.rebase = origin.host_rebase;
    in.origin = origin.scene;
    kernel_time = shade_plain(call, in, staged_out);
    if (out.lights) {
      const std::uint8_t* m = mask ? mask : samples.mask;
      const auto all = static_cast<std::uint32_t>(stats.lights);
      for (std::size_t i = 0; i < n; ++i) out.lights[i] = (m && m[i] == 0) ? 0u : all;
    }
  } else {
    // Bounds need the scene in the frame of the positions the tiles hold.
    const bool relative = options.origin_mode == OriginMode::Given || origin.host_rebase;
    const Scene frame_scene = relative ? moved(scene, origin.scene) : scene;
    const CulledCall culled{call, frame_scene, lights, options};
    kernel_time =
        shade_culled(culled, samples, mask, scan, origin.host_rebase, origin.scene, out, stats);
  }
  stats.total_seconds = seconds_since(t0);
  stats.kernel_seconds = kernel_time.value_or(stats.total_seconds);
  return stats;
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
  const LightModel lights = derive_lights(scene);
  const Plan plan = make_plan(ctx.info, options, scene, lights);
  const std::array<double, 3> origin =
      options.origin_mode == OriginMode::Given ? options.origin : std::array<double, 3>{0, 0, 0};
  const PackedScene packed = pack_scene(scene, lights, options.precision, origin, {0, 0, 0});
  ShadeStats stats = base_stats(plan, samples.count, lights.lights.size());
  cl::Program& program =
      get_program(ctx, "shade.cl", plan.config.build_options(), &stats.build_seconds);
  ShadingKernels& kernels = shading_kernels(ctx, program);
  const SceneBuffers buffers = upload_scene(ctx, packed);
  std::vector<cl::Event> events;
  cl_call([&] {
    KernelArgs args;
    args.dispatch = packed.dispatch;
    args.frame = &packed.frame;
    args.materials = buffers.materials();
    args.lights = buffers.lights();
    const std::size_t lanes = plan.config.lanes;
    const std::size_t whole = samples.count / lanes * lanes, tail = samples.count - whole;
    // The whole work-items straight from the caller's buffers, the rest through a work-item's
    // worth of device buffers padded with background samples.
    std::vector<KernelArgs> dispatches;
    std::vector<cl::Buffer> keep;
    if (whole > 0) {
      KernelArgs a = args;
      a.dispatch.count = whole;
      a.px = samples.px;
      a.py = samples.py;
      a.pz = samples.pz;
      a.nx = samples.nx;
      a.ny = samples.ny;
      a.nz = samples.nz;
      a.material_u32 = samples.material_u32;
      a.mask = samples.mask;
      a.rgb = out.rgb;
      a.ambient = out.ambient;
      a.diffuse = out.diffuse;
      a.specular = out.specular;
      dispatches.push_back(a);
    }
    const std::size_t real = options.precision == Precision::Reference ? 8 : 4;
    cl_mem user_out[4] = {out.rgb, out.ambient, out.diffuse, out.specular};
    cl::Buffer tail_out[4];
    if (tail > 0) {
      KernelArgs a = args;
      a.dispatch.count = lanes;
      auto padded = [&](cl_mem src, std::size_t elem) {
        cl::Buffer b(ctx.context, CL_MEM_READ_WRITE, lanes * elem);
        ctx.queue.enqueueFillBuffer(b, cl_uchar{0}, 0, lanes * elem);
        if (src) {
          const cl::Buffer from(src, true);
          ctx.queue.enqueueCopyBuffer(from, b, whole * elem, 0, tail * elem);
        }
        keep.push_back(b);
        return b();
      };
      a.px = padded(samples.px, 4);
      a.py = padded(samples.py, 4);
      a.pz = padded(samples.pz, 4);
      a.nx = padded(samples.nx, 4);
      a.ny = padded(samples.ny, 4);
      a.nz = padded(samples.nz, 4);
      if (samples.material_u32) a.material_u32 = padded(samples.material_u32, 4);
      // The padding is background, whatever the caller's mask says.
      std::vector<cl_uchar> pad_mask(lanes, 0);
      std::fill(pad_mask.begin(), pad_mask.begin() + tail, cl_uchar{1});
      cl::Buffer m(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, lanes, pad_mask.data());
      if (samples.mask) {
        const cl::Buffer from(samples.mask, true);
        ctx.queue.enqueueCopyBuffer(from, m, whole, 0, tail);
      }
      keep.push_back(m);
      a.mask = m();
      cl_mem* outs[4] = {&a.rgb, &a.ambient, &a.diffuse, &a.specular};
      for (int i = 0; i < 4; ++i) {
        if (!user_out[i]) continue;
        tail_out[i] = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, 3 * lanes * real);
        *outs[i] = tail_out[i]();
      }
      dispatches.push_back(a);
    }
    std::vector<cl::Buffer> lists;
    std::vector<cl_uint> leftovers(dispatches.size(), 0);
    std::vector<cl::Event> reads;
    for (std::size_t d = 0; d < dispatches.size(); ++d) {
      lists.push_back(general_list(ctx, dispatches[d].dispatch.count / lanes));
      dispatches[d].general_list = lists.back()();
      events.push_back(enqueue_shading(ctx, kernels, plan, dispatches[d]));
      read_general_count(ctx, lists.back(), &leftovers[d], reads);
    }
    cl::Event::waitForEvents(reads);
    for (std::size_t d = 0; d < dispatches.size(); ++d)
      if (leftovers[d] > 0)
        events.push_back(enqueue_kernel(ctx, kernels.general, plan, dispatches[d], leftovers[d]));
    for (int i = 0; i < 4; ++i) {
      if (!tail_out[i]()) continue;
      const cl::Buffer to(user_out[i], true);
      ctx.queue.enqueueCopyBuffer(tail_out[i], to, 0, 3 * whole * real, 3 * tail * real);
    }
    ctx.queue.finish();
    return 0;
  });
  stats.total_seconds = seconds_since(t0);
  stats.kernel_seconds = kernel_seconds(ctx, events).value_or(stats.total_seconds);
  return stats;
}

}  // namespace clshade
