// The device path: shading buffers that stay on the device, in the caller's command stream.
// Every buffer is checked against the context and the sample count before anything is enqueued;
// the samples' finiteness is checked on the device (kernels/shade.cl, validate_samples).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "clshade/errors.hpp"
#include "clshade/opencl_interop.hpp"
#include "context_impl.hpp"
#include "dispatch.hpp"
#include "light_model.hpp"
#include "pack.hpp"
#include "plan.hpp"
#include "shade_path.hpp"
#include "shader_call.hpp"
#include "validate.hpp"

namespace clshade {

struct PendingShade::State {
  explicit State(const Context& c) : context(c) {}
  Context context;  // a handle: the queue and the programs outlive the call
  Context::Impl* ctx = nullptr;
  std::vector<cl::Buffer> buffers;  // the scene, the states, the padded tail
  cl::Buffer state;
  // The destination of a non-blocking read: shared with a callback on `done`, so that it
  // outlives a PendingShade dropped before its commands complete.
  std::shared_ptr<StateCounts> counts = std::make_shared<StateCounts>();
  std::vector<cl::Event> kernels;
  cl::Event done;
  ShadeStats stats;
  NonFinitePolicy policy = NonFinitePolicy::Reject;
  std::chrono::steady_clock::time_point t0;
  bool waited = false;
};

PendingShade::PendingShade() = default;
PendingShade::~PendingShade() = default;
PendingShade::PendingShade(PendingShade&&) noexcept = default;
PendingShade& PendingShade::operator=(PendingShade&&) noexcept = default;
PendingShade::PendingShade(std::unique_ptr<State> state) : state_(std::move(state)) {}
PendingShade make_pending_shade(std::unique_ptr<PendingShade::State> state) {
  return PendingShade(std::move(state));
}

cl_event PendingShade::event() const {
  return state_ && !state_->waited ? state_->done() : nullptr;
}

ShadeStats PendingShade::wait() {
  if (!state_ || state_->waited)
    throw Error("PendingShade::wait: nothing to wait for (called twice, or on a moved-from one)");
  State& s = *state_;
  s.waited = true;
  cl_call([&] {
    s.done.wait();
    return 0;
  });
  const StateCounts& counts = *s.counts;
  if (counts.nonfinite > 0 && s.policy == NonFinitePolicy::Reject) {
    throw InputError(std::to_string(counts.nonfinite) +
                     " samples have non-finite positions or normals; the first is sample " +
                     std::to_string(counts.first_nonfinite) +
                     " (nothing was shaded; fix or mask them, or shade them as 0 with "
                     "NonFinitePolicy::ShadeAsZero)");
  }
  s.stats.nonfinite_samples = counts.nonfinite;
  s.stats.kernel_seconds = kernel_seconds(*s.ctx, s.kernels);
  s.stats.total_seconds = seconds_since(s.t0);
  return s.stats;
}

namespace {

// The buffer's context and size, checked: a buffer of another context, or one too small for
// `count` elements of `element` bytes, is an InputError naming it.
void check_buffer(const Context::Impl& ctx, cl_mem m, const char* name, std::size_t count,
                  std::size_t element, const char* what) {
  cl_context c = nullptr;
  std::size_t size = 0;
  cl_int err = clGetMemObjectInfo(m, CL_MEM_CONTEXT, sizeof(c), &c, nullptr);
  if (err == CL_SUCCESS) err = clGetMemObjectInfo(m, CL_MEM_SIZE, sizeof(size), &size, nullptr);
  if (err != CL_SUCCESS)
    throw InputError(std::string("shade_device: ") + name + " is not a valid buffer (" +
                     opencl_error_name(err) + ")");
  if (c != ctx.context())
    throw InputError(std::string("shade_device: ") + name +
                     " belongs to another OpenCL context than the shader's; create it in "
                     "opencl_context(shader.context())");
  if (size < count * element)
    throw InputError(std::string("shade_device: ") + name + " holds " + std::to_string(size) +
                     " bytes; " + std::to_string(count) + " samples need " +
                     std::to_string(count * element) + " (" + what + ")");
}

// The caller's wait list, checked before anything is enqueued: a null event, or one of another
// context, would otherwise fail inside the driver halfway through the call.
std::vector<cl::Event> checked_wait_list(const Context::Impl& ctx,
                                         const std::vector<cl_event>& wait_list) {
  std::vector<cl::Event> events;
  for (std::size_t i = 0; i < wait_list.size(); ++i) {
    const std::string name = "enqueue_shade: wait_list[" + std::to_string(i) + "]";
    if (!wait_list[i]) throw InputError(name + " is null; pass only events that exist");
    cl_context c = nullptr;
    const cl_int err = clGetEventInfo(wait_list[i], CL_EVENT_CONTEXT, sizeof(c), &c, nullptr);
    if (err != CL_SUCCESS)
      throw InputError(name + " is not a valid event (" + opencl_error_name(err) + ")");
    if (c != ctx.context())
      throw InputError(name +
                       " belongs to another OpenCL context than the shader's; a queue can wait "
                       "only for events of its own context");
    events.push_back(cl::Event(wait_list[i], true));
  }
  return events;
}

// Everything a device call is given, checked before anything is enqueued, whatever the count:
// options, the sample count, and each buffer's context and size (null buffers are refused only
// where `count` samples need them).
void check_device_call(const Context::Impl& ctx, const DeviceSamples& samples,
                       const DeviceOutputs& out, const ShadeOptions& options) {
  if (options.half_storage) throw InputError("shade_device: half storage takes host arrays");
  if (!std::isfinite(options.cull_threshold))
    throw InputError("cull threshold " + std::to_string(options.cull_threshold) +
                     " is not a finite number (a negative one turns culling off)");
  if (options.cull_threshold >= 0)
    throw InputError("shade_device: light culling takes host arrays (Shader::shade)");
  if (options.origin_mode == OriginMode::Auto)
    throw InputError(
        "shade_device: OriginMode::Auto needs the positions on the host; give positions "
        "relative to an origin (OriginMode::Given) instead");
  check_options(options, Outputs{}, 0);
  const std::size_t n = samples.count;
  // Sample indices are 32-bit on the device (the first non-finite one, the general list).
  if (n > 0xffffffffu)
    throw InputError("shade_device: " + std::to_string(n) +
                     " samples are more than one call takes (2^32 - 1); split them into several "
                     "calls");
  const bool dbl = options.precision == Precision::Reference;
  const std::size_t real = dbl ? 8 : 4;
  const DeviceBuffer* in[6] = {&samples.px, &samples.py, &samples.pz,
                               &samples.nx, &samples.ny, &samples.nz};
  const char* in_names[6] = {"px", "py", "pz", "nx", "ny", "nz"};
  for (int i = 0; i < 6; ++i) {
    if (*in[i])
      check_buffer(ctx, in[i]->mem, in_names[i], n, 4, "1 float each");
    else if (n > 0)
      throw InputError(std::string("shade_device: the ") + in_names[i] + " buffer is null");
  }
  if (samples.material_u32)
    check_buffer(ctx, samples.material_u32.mem, "material_u32", n, 4, "1 uint32 each");
  if (samples.mask) check_buffer(ctx, samples.mask.mem, "mask", n, 1, "1 byte each");
  if (!out.rgb && n > 0) throw InputError("shade_device: the rgb output buffer is null");
  const char* unit = dbl ? "3 doubles each, for precision 'reference'" : "3 floats each";
  const DeviceBuffer* outs[4] = {&out.rgb, &out.ambient, &out.diffuse, &out.specular};
  const char* out_names[4] = {"rgb", "ambient", "diffuse", "specular"};
  for (int i = 0; i < 4; ++i)
    if (*outs[i]) check_buffer(ctx, outs[i]->mem, out_names[i], n, 3 * real, unit);
}

// The call's three programs, built or loaded, and what getting them ready cost. The general
// kernel is enqueued whatever the plain one lists: the host does not wait to see.
struct DevicePrograms {
  ProgramEntry* plain = nullptr;
  cl::Kernel* general = nullptr;
  cl::Kernel* validate = nullptr;
  double build_seconds = 0.0;
  bool specialised = false;
};

DevicePrograms device_programs(Context::Impl& ctx, const Plan& plan, Specialise specialise) {
  DevicePrograms d;
  const PlainChoice chosen = plain_program(ctx, plan, specialise);
  d.plain = chosen.program.entry;
  d.specialised = chosen.specialised;
  d.build_seconds = chosen.program.seconds();
  for (KernelRole role : {KernelRole::General, KernelRole::Validate}) {
    const ReadyProgram r = ready_program(ctx, plan, role);
    store_in_background(ctx, plan, r, role);
    d.build_seconds += r.seconds();
    (role == KernelRole::General ? d.general : d.validate) = &kernel_of(*r.entry);
  }
  return d;
}

// The whole work-items, straight from the caller's buffers.
KernelArgs whole_part(const KernelArgs& args, const DeviceSamples& samples,
                      const DeviceOutputs& out, std::size_t whole) {
  KernelArgs a = args;
  a.dispatch.count = whole;
  a.px = samples.px.mem;
  a.py = samples.py.mem;
  a.pz = samples.pz.mem;
  a.nx = samples.nx.mem;
  a.ny = samples.ny.mem;
  a.nz = samples.nz.mem;
  a.material_u32 = samples.material_u32.mem;
  a.mask = samples.mask.mem;
  a.rgb = out.rgb.mem;
  a.ambient = out.ambient.mem;
  a.diffuse = out.diffuse.mem;
  a.specular = out.specular.mem;
  return a;
}

// The last `tail` samples, fewer than a work-item, through a work-item's worth of device
// buffers padded with background samples; the buffers are the pending call's.
struct TailPart {
  KernelArgs args;
  cl::Buffer out[4];  // copied back into the caller's outputs after shading
  cl::Buffer state;
};

TailPart tail_part(Context::Impl& ctx, PendingShade::State& pending, const KernelArgs& args,
                   const DeviceSamples& samples, const cl_mem user_out[4], std::size_t whole,
                   std::size_t tail, std::size_t lanes, std::size_t real) {
  TailPart t;
  KernelArgs& a = t.args;
  a = args;
  a.dispatch.count = lanes;
  a.dispatch.tile_base = whole;  // so that the tail's samples are reported by their index
  // A state of its own: shade_general takes every work-item its state lists, and the tail's
  // work-item 0 is not the whole part's.
  t.state = call_state(ctx, 1);
  pending.buffers.push_back(t.state);
  a.state = t.state();
  auto padded = [&](cl_mem src, std::size_t elem) {
    cl::Buffer b(ctx.context, CL_MEM_READ_WRITE, lanes * elem);
    ctx.queue.enqueueFillBuffer(b, cl_uchar{0}, 0, lanes * elem);
    if (src) ctx.queue.enqueueCopyBuffer(cl::Buffer(src, true), b, whole * elem, 0, tail * elem);
    pending.buffers.push_back(b);
    return b();
  };
  a.px = padded(samples.px.mem, 4);
  a.py = padded(samples.py.mem, 4);
  a.pz = padded(samples.pz.mem, 4);
  a.nx = padded(samples.nx.mem, 4);
  a.ny = padded(samples.ny.mem, 4);
  a.nz = padded(samples.nz.mem, 4);
  if (samples.material_u32) a.material_u32 = padded(samples.material_u32.mem, 4);
  // The padding is background, whatever the caller's mask says.
  std::vector<cl_uchar> pad_mask(lanes, 0);
  std::fill(pad_mask.begin(), pad_mask.begin() + tail, cl_uchar{1});
  cl::Buffer m(ctx.context, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, lanes, pad_mask.data());
  if (samples.mask)
    ctx.queue.enqueueCopyBuffer(cl::Buffer(samples.mask.mem, true), m, whole, 0, tail);
  pending.buffers.push_back(m);
  a.mask = m();
  // The tail's outputs start as the caller's values: a rejected call, which shades nothing,
  // then copies back what was there.
  cl_mem* outs[4] = {&a.rgb, &a.ambient, &a.diffuse, &a.specular};
  for (int i = 0; i < 4; ++i) {
    if (!user_out[i]) continue;
    t.out[i] = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, 3 * lanes * real);
    ctx.queue.enqueueCopyBuffer(cl::Buffer(user_out[i], true), t.out[i], 3 * whole * real, 0,
                                3 * tail * real);
    pending.buffers.push_back(t.out[i]);
    *outs[i] = t.out[i]();
  }
  return t;
}

void CL_CALLBACK release_counts(cl_event, cl_int, void* counts) {
  delete static_cast<std::shared_ptr<StateCounts>*>(counts);
}

// Enqueues the read of the call's counts, which completes the call (`done`). The counts are
// shared with a callback on it, so that they outlive a PendingShade dropped before then.
void read_counts_when_done(Context::Impl& ctx, PendingShade::State& pending) {
  std::vector<cl::Event> reads;
  read_counts(ctx, pending.state, pending.counts.get(), reads);
  pending.done = reads.back();
  auto* keep = new std::shared_ptr<StateCounts>(pending.counts);
  const cl_int err = clSetEventCallback(pending.done(), CL_COMPLETE, release_counts, keep);
  if (err != CL_SUCCESS) {
    // Without the callback the counts must outlive the read some other way: wait for it.
    delete keep;
    pending.done.wait();
  }
}

}  // namespace

PendingShade enqueue_shade(const Shader& shader, const Scene& scene, const DeviceSamples& samples,
                           const DeviceOutputs& out, const ShadeOptions& options,
                           const std::vector<cl_event>& wait_list) {
  auto pending = std::make_unique<PendingShade::State>(shader.context());
  pending->t0 = std::chrono::steady_clock::now();
  pending->policy = options.nonfinite;
  Context::Impl& ctx = context_impl(shader.context());
  check_device_call(ctx, samples, out, options);
  const std::size_t n = samples.count;
  const bool dbl = options.precision == Precision::Reference;
  const std::size_t real = dbl ? 8 : 4;
  std::vector<cl::Event> user_wait = checked_wait_list(ctx, wait_list);
  const LightModel lights = derive_lights(scene);
  const Plan plan = make_plan(ctx.info, options, scene, lights);
  const std::array<double, 3> origin =
      options.origin_mode == OriginMode::Given ? options.origin : std::array<double, 3>{0, 0, 0};
  const PackedScene packed = pack_scene(scene, lights, options.precision, origin, {0, 0, 0});

  std::lock_guard<std::recursive_mutex> lock(ctx.mutex);
  pending->ctx = &ctx;
  pending->stats = base_stats(plan, n, lights.lights.size());
  const DevicePrograms programs = device_programs(ctx, plan, options.specialise);
  pending->stats.build_seconds = programs.build_seconds;
  pending->stats.specialised = programs.specialised;
  ProgramEntry& plain = *programs.plain;
  cl::Kernel& general = *programs.general;
  cl::Kernel& validate = *programs.validate;
  cl_call([&] {
    const SceneBuffers scene_buffers = upload_scene(ctx, packed);
    pending->buffers = {scene_buffers.lights, scene_buffers.materials};
    const std::size_t lanes = plan.config.lanes;
    const std::size_t whole = n / lanes * lanes, tail = n - whole;
    KernelArgs args;
    args.dispatch = packed.dispatch;
    args.frame = &packed.frame;
    args.materials = scene_buffers.materials();
    args.lights = scene_buffers.lights();
    args.dispatch.flags |= options.nonfinite == NonFinitePolicy::Reject
                               ? CLSHADE_FLAG_REJECT_NONFINITE
                               : CLSHADE_FLAG_ZERO_NONFINITE;
    pending->state = call_state(ctx, (n + lanes - 1) / lanes);
    args.state = pending->state();
    if (!user_wait.empty()) ctx.queue.enqueueMarkerWithWaitList(&user_wait);
    // The whole work-items straight from the caller's buffers, the rest through a work-item's
    // worth of device buffers padded with background samples. Both are checked before either
    // is shaded: the validation kernels run first.
    std::vector<KernelArgs> dispatches;
    if (whole > 0) dispatches.push_back(whole_part(args, samples, out, whole));
    cl_mem user_out[4] = {out.rgb.mem, out.ambient.mem, out.diffuse.mem, out.specular.mem};
    std::optional<TailPart> t;
    if (tail > 0) {
      t = tail_part(ctx, *pending, args, samples, user_out, whole, tail, lanes, real);
      dispatches.push_back(t->args);
    }
    // Every part is validated into the call's state; the tail's state then takes its counts.
    for (const KernelArgs& a : dispatches) {
      KernelArgs v = a;
      v.state = pending->state();
      pending->kernels.push_back(enqueue_kernel(ctx, validate, plan, v, a.dispatch.count / lanes));
    }
    if (t)
      ctx.queue.enqueueCopyBuffer(pending->state, t->state,
                                  CLSHADE_STATE_NONFINITE * sizeof(cl_uint),
                                  CLSHADE_STATE_NONFINITE * sizeof(cl_uint), 2 * sizeof(cl_uint));
    for (const KernelArgs& a : dispatches)
      pending->kernels.push_back(enqueue_shading(ctx, plain, plan, a));
    for (const KernelArgs& a : dispatches)
      pending->kernels.push_back(enqueue_kernel(
          ctx, general, plan, a, std::max<std::size_t>(a.dispatch.count / lanes, 1)));
    for (int i = 0; t && i < 4; ++i) {
      if (!t->out[i]()) continue;
      ctx.queue.enqueueCopyBuffer(t->out[i], cl::Buffer(user_out[i], true), 0, 3 * whole * real,
                                  3 * tail * real);
    }
    read_counts_when_done(ctx, *pending);
    return 0;
  });
  return make_pending_shade(std::move(pending));
}

ShadeStats shade_device(const Shader& shader, const Scene& scene, const DeviceSamples& samples,
                        const DeviceOutputs& out, const ShadeOptions& options) {
  if (samples.count == 0) {
    // Nothing to shade, but the call is checked as any other: a mistake found at 0 samples is
    // one that will not surface at the first real frame.
    check_device_call(context_impl(shader.context()), samples, out, options);
    return ShadeStats{};
  }
  return enqueue_shade(shader, scene, samples, out, options).wait();
}

}  // namespace clshade
