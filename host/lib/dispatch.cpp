#include "dispatch.hpp"

#include <algorithm>
#include <chrono>

#include "clshade/errors.hpp"

namespace clshade {

namespace {

void set_arg(cl::Kernel& k, cl_uint index, std::size_t size, const void* value) {
  const cl_int err = clSetKernelArg(k(), index, size, value);
  if (err != CL_SUCCESS) throw OpenCLError("clSetKernelArg(" + std::to_string(index) + ")", err);
}

void set_mem(cl::Kernel& k, cl_uint index, cl_mem m) { set_arg(k, index, sizeof(cl_mem), &m); }

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

}  // namespace

std::size_t global_size(const Context::Impl& ctx, const Plan& plan, std::size_t work_items) {
  std::size_t global = round_up(work_items, plan.local_size);
  // PoCL compiles a separate work-group function (0.2 to 0.4 s each on a 2-core AMD EPYC) for
  // grids narrower than 65535 work-items ("smallgrid") and for wider ones. On CPU devices every
  // dispatch is at least that wide, so that one compiled function serves every call: the extra
  // work-items return at once, about 0.2 ms for the 1024 work-groups of the smallest call.
  if (ctx.info.is_cpu) global = std::max(global, round_up(kMinimumCpuGrid, plan.local_size));
  return global;
}

cl::Buffer call_state(Context::Impl& ctx, std::size_t work_items, cl::CommandQueue* queue) {
  cl::CommandQueue& q = queue ? *queue : ctx.queue;
  return cl_call([&] {
    cl::Buffer state(ctx.context, CL_MEM_READ_WRITE,
                     (CLSHADE_STATE_LIST + std::max<std::size_t>(work_items, 1)) * sizeof(cl_uint));
    // Fills: their pattern is copied when they are enqueued (a non-blocking write's source
    // would have to outlive this function).
    q.enqueueFillBuffer(state, cl_uint{0}, 0, 2 * sizeof(cl_uint));
    q.enqueueFillBuffer(state, cl_uint{0xffffffffu}, 2 * sizeof(cl_uint), sizeof(cl_uint));
    return state;
  });
}

cl::Kernel& kernel_of(ProgramEntry& entry) {
  if (!entry.kernel)
    entry.kernel = cl_call([&] { return cl::Kernel(entry.program, entry.kernel_name.c_str()); });
  return *entry.kernel;
}

double first_launch(Context::Impl& ctx, ProgramEntry& entry, const Plan& plan,
                    cl::CommandQueue* queue) {
  if (entry.launched) return 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  KernelArgs args;  // no samples: every work-item returns at once, touching no buffer
  const std::vector<unsigned char> frame(plan.config.precision == Precision::Reference
                                             ? sizeof(clshade_frame_f64)
                                             : sizeof(clshade_frame_f32),
                                         0);
  args.frame = &frame;
  cl_call([&] {
    cl::Buffer state = call_state(ctx, 0, queue);
    args.state = state();
    enqueue_kernel(ctx, kernel_of(entry), plan, args, 1, queue).wait();
    return 0;
  });
  entry.launched = true;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

cl::Event enqueue_kernel(Context::Impl& ctx, cl::Kernel& k, const Plan& plan, const KernelArgs& a,
                         std::size_t work_items, cl::CommandQueue* queue) {
  // The order of kernels/shade.cl's SHADE_PARAMETERS.
  cl_uint i = 0;
  set_arg(k, i++, sizeof(a.dispatch), &a.dispatch);
  set_arg(k, i++, a.frame->size(), a.frame->data());
  for (cl_mem m :
       {a.px, a.py, a.pz, a.nx, a.ny, a.nz, a.material_u32, a.material_u16, a.mask, a.materials,
        a.lights, a.tile_starts, a.tile_lights, a.rgb, a.ambient, a.diffuse, a.specular, a.state})
    set_mem(k, i++, m);
  cl::Event event;
  if (work_items == 0) return event;
  cl_call([&] {
    (queue ? *queue : ctx.queue)
        .enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global_size(ctx, plan, work_items)),
                              cl::NDRange(plan.local_size), nullptr, &event);
    return 0;
  });
  return event;
}

cl::Event enqueue_shading(Context::Impl& ctx, ProgramEntry& plain, const Plan& plan,
                          const KernelArgs& args) {
  return enqueue_kernel(ctx, kernel_of(plain), plan, args, args.dispatch.count / plan.config.lanes);
}

std::optional<double> kernel_seconds(const Context::Impl& ctx, std::vector<cl::Event>& events) {
  if (!ctx.profiling) return std::nullopt;
  return cl_call([&] {
    double s = 0;
    for (cl::Event& e : events) {
      if (!e()) continue;
      s += 1e-9 * static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                      e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
    }
    return s;
  });
}

}  // namespace clshade
