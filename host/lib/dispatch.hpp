// Stage 5 of a shading call: the kernel's arguments, bound in one place, and its launch.
#pragma once

#include <cstddef>
#include <vector>

#include "context_impl.hpp"
#include "layout.h"
#include "plan.hpp"

namespace clshade {

// Everything kernels/shade.cl's `shade` takes, by name. Null buffers are optional inputs
// (material indices, mask, tile lists) and outputs (the separate terms) that are absent.
struct KernelArgs {
  clshade_dispatch dispatch{};
  const std::vector<unsigned char>* frame = nullptr;  // clshade_frame_f32 or _f64
  cl_mem px = nullptr, py = nullptr, pz = nullptr;
  cl_mem nx = nullptr, ny = nullptr, nz = nullptr;
  cl_mem material_u32 = nullptr, material_u16 = nullptr, mask = nullptr;
  cl_mem materials = nullptr, lights = nullptr;
  cl_mem tile_starts = nullptr, tile_lights = nullptr;
  cl_mem rgb = nullptr, ambient = nullptr, diffuse = nullptr, specular = nullptr;
  // The call's state (kernels/layout.h, CLSHADE_STATE_*): counts, and the work-items shade
  // leaves to shade_general.
  cl_mem state = nullptr;
};

// A state buffer for a call over `work_items` work-items (kernels/layout.h, CLSHADE_STATE_*),
// its counts set in the order of `queue` (the Context's when null).
cl::Buffer call_state(Context::Impl& ctx, std::size_t work_items,
                      cl::CommandQueue* queue = nullptr);

// The program's kernel, created once and kept with it.
cl::Kernel& kernel_of(ProgramEntry& entry);

// Launches the program's kernel once over no samples, unless it has been launched in this
// Context: PoCL compiles a kernel's work-group function at its first launch (0.2 to 0.4 s on a
// 2-core AMD EPYC, docs/PERFORMANCE.md), and this keeps that out of a dispatch that is being
// timed and in the binary stored afterwards. Returns the seconds it took (0 when there was
// nothing to do). `queue`: another queue of the Context's device (a background build's), else
// the Context's own.
double first_launch(Context::Impl& ctx, ProgramEntry& entry, const Plan& plan,
                    cl::CommandQueue* queue = nullptr);

// The global size a dispatch of `work_items` is launched with (dispatch.cpp says why CPU grids
// are never narrow).
inline constexpr std::size_t kMinimumCpuGrid = 65536;
std::size_t global_size(const Context::Impl& ctx, const Plan& plan, std::size_t work_items);

// Sets every argument of `kernel` and enqueues it over `work_items` on `queue` (the Context's
// when null); returns its event. Nothing is enqueued for 0 work-items.
cl::Event enqueue_kernel(Context::Impl& ctx, cl::Kernel& kernel, const Plan& plan,
                         const KernelArgs& args, std::size_t work_items,
                         cl::CommandQueue* queue = nullptr);

// A plain kernel over args.dispatch.count samples (a multiple of the plan's lanes).
cl::Event enqueue_shading(Context::Impl& ctx, ProgramEntry& plain, const Plan& plan,
                          const KernelArgs& args);

// Device time of finished kernels from profiling, or nothing when the queue cannot profile.
std::optional<double> kernel_seconds(const Context::Impl& ctx, std::vector<cl::Event>& events);

}  // namespace clshade
