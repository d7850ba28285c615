#include "dispatch.hpp"

#include <algorithm>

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

ShadingKernels& shading_kernels(Context::Impl& ctx, cl::Program& program) {
  auto it = ctx.kernels.find(program());
  if (it == ctx.kernels.end()) {
    ShadingKernels k = cl_call([&] {
      return ShadingKernels{cl::Kernel(program, "shade"), cl::Kernel(program, "shade_general")};
    });
    it = ctx.kernels.emplace(program(), std::move(k)).first;
  }
  return it->second;
}

cl::Event enqueue_kernel(Context::Impl& ctx, cl::Kernel& k, const Plan& plan, const KernelArgs& a,
                         std::size_t work_items) {
  // The order of kernels/shade.cl's SHADE_PARAMETERS.
  cl_uint i = 0;
  set_arg(k, i++, sizeof(a.dispatch), &a.dispatch);
  set_arg(k, i++, a.frame->size(), a.frame->data());
  for (cl_mem m : {a.px, a.py, a.pz, a.nx, a.ny, a.nz, a.material_u32, a.material_u16, a.mask,
                   a.materials, a.lights, a.tile_starts, a.tile_lights, a.rgb, a.ambient, a.diffuse,
                   a.specular, a.general_list})
    set_mem(k, i++, m);
  cl::Event event;
  if (work_items == 0) return event;
  cl_call([&] {
    ctx.queue.enqueueNDRangeKernel(k, cl::NullRange,
                                   cl::NDRange(round_up(work_items, plan.local_size)),
                                   cl::NDRange(plan.local_size), nullptr, &event);
    return 0;
  });
  return event;
}

cl::Event enqueue_shading(Context::Impl& ctx, ShadingKernels& kernels, const Plan& plan,
                          const KernelArgs& args) {
  return enqueue_kernel(ctx, kernels.plain, plan, args, args.dispatch.count / plan.config.lanes);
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
