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

// The call state's counts (kernels/layout.h), as the host reads them back.
struct StateCounts {
  cl_uint general = 0, nonfinite = 0, first_nonfinite = 0;
};
// A non-blocking read of them, after the commands enqueued so far.
void read_counts(Context::Impl& ctx, const cl::Buffer& state, StateCounts* counts,
                 std::vector<cl::Event>& reads);

struct PlainCall {
  Context::Impl& ctx;
  const Plan& plan;
  ProgramEntry& program;  // the plain kernel's
  const PackedScene& scene;
  const SceneBuffers& buffers;
  std::size_t memory_budget_bytes = 0;
  // Culling: per-tile lists over samples in tile order (null: every light everywhere).
  const TileLists* lists = nullptr;
  unsigned tile_size = 0;
};

struct PlainResult {
  std::optional<double> kernel_seconds;  // when the queue can profile
  double compile_seconds = 0.0;          // the general kernel's first launch, if this had it
};

// Shades `in` into `out`. Work-items the plain kernel leaves (several materials, a light 1e-30
// or 1e20 away) are shaded by the general kernel, compiled only when some call needs it.
PlainResult shade_plain(const PlainCall& call, const StageInputs& in, const StageOutputs& out);

}  // namespace clshade
