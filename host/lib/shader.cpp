// A shading call as its stages: validate (validate.cpp), plan (plan.cpp), pack (pack.cpp),
// stage and dispatch (shade_path.cpp, stage.cpp, dispatch.cpp), with culling as a wrapper
// around the plain path (cull_path.cpp). docs/ARCHITECTURE.md describes each.
#include "clshade/shader.hpp"

#include <chrono>
#include <mutex>

#include "background.hpp"
#include "clshade/errors.hpp"
#include "context_impl.hpp"
#include "cull_path.hpp"
#include "dispatch.hpp"
#include "light_model.hpp"
#include "pack.hpp"
#include "plan.hpp"
#include "program_cache.hpp"
#include "shade_path.hpp"
#include "shader_call.hpp"
#include "validate.hpp"

namespace clshade {

namespace {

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

}  // namespace

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ShadeStats base_stats(const Plan& plan, std::size_t samples, std::size_t lights) {
  ShadeStats stats;
  stats.samples = samples;
  stats.lights = lights;
  stats.vector_width = plan.config.lanes;
  stats.mean_lights = static_cast<double>(lights);
  return stats;
}

ReadyProgram ready_program(Context::Impl& ctx, const Plan& plan, KernelRole role) {
  ReadyProgram r;
  r.entry = &get_program(ctx, plan.entry(role), plan.options(role), &r.build_seconds, &r.origin);
  r.launch_seconds = first_launch(ctx, *r.entry, plan);
  return r;
}

void store_in_background(Context::Impl& ctx, const Plan& plan, const ReadyProgram& r,
                         KernelRole role) {
  if (r.origin != ProgramOrigin::Built || !r.entry->built_here) return;
  if (builder_setting().mode != BuildMode::Process) return;
  r.entry->built_here = false;
  BuildJob job{plan.entry(role), plan.options(role), plan, true};
  background_builds(ctx).request(job);
}

PlainChoice plain_program(Context::Impl& ctx, const Plan& plan, Specialise policy) {
  PlainChoice c{{}, plan, plan.config.specialised};
  const std::string entry = plan.entry(KernelRole::Plain),
                    options = plan.options(KernelRole::Plain);
  if (plan.config.specialised && policy == Specialise::WhenReady &&
      builder_setting().mode != BuildMode::Wait) {
    BackgroundBuilds& builds = background_builds(ctx);
    const std::string key = program_key(ctx, entry, options);
    ProgramEntry* ready = nullptr;
    double seconds = 0;
    ProgramOrigin origin = ProgramOrigin::Memory;
    if (!builds.pending(key)) {
      ready = find_program(ctx, entry, options, &seconds, &origin);
      if (!ready) {
        const auto t0 = std::chrono::steady_clock::now();
        ready = builds.take(key);
        seconds = seconds_since(t0);  // loaded and launched on a thread: only moved in here
      }
    }
    if (ready) {
      c.program.entry = ready;
      c.program.origin = origin;
      c.program.build_seconds = seconds;
      c.program.launch_seconds = first_launch(ctx, *ready, plan);
      return c;
    }
    builds.request(BuildJob{entry, options, plan, false});
    c.plan.config = plan.config.generic();
    c.specialised = false;
  }
  c.program = ready_program(ctx, c.plan, KernelRole::Plain);
  store_in_background(ctx, c.plan, c.program, KernelRole::Plain);
  return c;
}

std::string Shader::kernel_options(const Scene& scene, const ShadeOptions& options) const {
  const Context::Impl& ctx = context_impl(context_);
  return make_plan(ctx.info, options, scene, derive_lights(scene)).options(KernelRole::Plain);
}

Shader::Shader(const Context& context) : context_(context) { context_impl(context_); }

PrepareStats Shader::prepare(const Scene& scene, const ShadeOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  Context::Impl& ctx = context_impl(context_);
  std::lock_guard<std::recursive_mutex> lock(ctx.mutex);
  const Plan plan = make_plan(ctx.info, options, scene, derive_lights(scene));
  // Every kernel a call may launch: the first shade after this compiles nothing, whether its
  // samples need the general kernel or come from device buffers.
  PrepareStats stats;
  bool first = true;
  for (KernelRole role : {KernelRole::Plain, KernelRole::General, KernelRole::Validate}) {
    const ReadyProgram r = ready_program(ctx, plan, role);
    if (first) {
      stats.source = r.origin == ProgramOrigin::Memory ? PrepareStats::Source::Memory
                     : r.origin == ProgramOrigin::Disk ? PrepareStats::Source::Disk
                                                       : PrepareStats::Source::Built;
      first = false;
    }
    stats.build_seconds += r.build_seconds;
    stats.first_launch_seconds += r.launch_seconds;
    const auto t_store = std::chrono::steady_clock::now();
    if (store_program(ctx, *r.entry)) {
      stats.stored = true;
      stats.store_seconds += seconds_since(t_store);
    }
  }
  stats.seconds = seconds_since(t0);
  return stats;
}

ShadeStats Shader::shade(const Scene& scene, const Samples& samples, const Outputs& out,
                         const ShadeOptions& options) const {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = samples.size();
  check_options(options, out, n);
  Context::Impl& ctx = context_impl(context_);
  const bool want_box = options.origin_mode == OriginMode::Auto || options.cull_threshold >= 0;
  const SampleScan scan = validate_samples(scene, samples, &out, options, want_box);
  if (n == 0) return ShadeStats{};

  const LightModel lights = derive_lights(scene);
  const Plan plan = make_plan(ctx.info, options, scene, lights);
  const Origins origin = origins(options, scan);
  const PackedScene packed =
      pack_scene(scene, lights, options.precision, origin.scene, origin.device);

  std::lock_guard<std::recursive_mutex> lock(ctx.mutex);
  ShadeStats stats = base_stats(plan, n, lights.lights.size());
  stats.nonfinite_samples = scan.nonfinite;
  const PlainChoice chosen = plain_program(ctx, plan, options.specialise);
  stats.build_seconds = chosen.program.seconds();
  stats.specialised = chosen.specialised;
  const SceneBuffers buffers = upload_scene(ctx, packed);
  const PlainCall call{ctx,    chosen.plan, *chosen.program.entry,
                       packed, buffers,     options.memory_budget_bytes};
  const std::uint8_t* mask = scan.mask.empty() ? nullptr : scan.mask.data();
  StageOutputs staged_out;
  staged_out.rgb = out.rgb.data;
  staged_out.ambient = out.ambient.data;
  staged_out.diffuse = out.diffuse.data;
  staged_out.specular = out.specular.data;
  staged_out.rgb_double = out.rgb_double.data;

  PlainResult result;
  if (!culling_applies(options, lights)) {
    StageInputs in;
    in.samples = &samples;
    in.mask = mask;
    in.rebase = origin.host_rebase;
    in.origin = origin.scene;
    result = shade_plain(call, in, staged_out);
    if (out.lights) {
      const std::uint8_t* m = mask ? mask : samples.mask;
      const auto all = static_cast<std::uint32_t>(stats.lights);
      for (std::size_t i = 0; i < n; ++i) out.lights.data[i] = (m && m[i] == 0) ? 0u : all;
    }
  } else {
    // Bounds need the scene in the frame of the positions the tiles hold.
    const bool relative = options.origin_mode == OriginMode::Given || origin.host_rebase;
    const Scene frame_scene = relative ? moved(scene, origin.scene) : scene;
    const CulledCall culled{call, frame_scene, lights, options};
    result =
        shade_culled(culled, samples, mask, scan, origin.host_rebase, origin.scene, out, stats);
  }
  stats.build_seconds += result.compile_seconds;
  stats.kernel_seconds = result.kernel_seconds;
  stats.total_seconds = seconds_since(t0);
  return stats;
}

}  // namespace clshade
