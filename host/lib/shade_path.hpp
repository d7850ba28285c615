// The plain shading path: stage the samples chunk by chunk and dispatch the kernel over each.
// The culled path (cull_path.hpp) wraps it; Shader::shade and shade_device call it.
#pragma once

#include <optional>

#include "context_impl.hpp"
#include "cull.hpp"
#include "pack.hpp"
#include "plan.hpp"
#include "stage.hpp"

namespace clshade {

// The scene's buffers on the device, uploaded once per call whatever the chunking.
struct SceneBuffers {
  cl::Buffer lights, materials;
};
SceneBuffers upload_scene(Context::Impl& ctx, const PackedScene& scene);

// A list buffer for the plain kernel's leftovers (KernelArgs::general_list), zeroed in queue
// order, and the non-blocking read of its count into `count`.
cl::Buffer general_list(Context::Impl& ctx, std::size_t work_items);
void read_general_count(Context::Impl& ctx, const cl::Buffer& list, cl_uint* count,
                        std::vector<cl::Event>& reads);

struct PlainCall {
  Context::Impl& ctx;
  const Plan& plan;
  ShadingKernels& kernels;
  const PackedScene& scene;
  const SceneBuffers& buffers;
  std::size_t memory_budget_bytes = 0;
  // Culling: per-tile lists over samples in tile order (null: every light everywhere).
  const TileLists* lists = nullptr;
  unsigned tile_size = 0;
};

// Shades `in` into `out`; returns the kernels' device time when the queue can profile.
// Work-items the plain kernel leaves (several materials, a light 1e-30 or 1e20 away) are
// shaded by the general kernel, compiled only when some call needs it.
std::optional<double> shade_plain(const PlainCall& call, const StageInputs& in,
                                  const StageOutputs& out);

}  // namespace clshade
