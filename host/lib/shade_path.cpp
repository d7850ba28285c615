#include "shade_path.hpp"

#include <vector>

#include "dispatch.hpp"
#include "shader_call.hpp"

namespace clshade {

SceneBuffers upload_scene(Context::Impl& ctx, const PackedScene& scene) {
  return cl_call([&] {
    SceneBuffers b;
    b.lights = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, scene.lights.size(),
                          const_cast<unsigned char*>(scene.lights.data()));
    b.materials =
        cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, scene.materials.size(),
                   const_cast<unsigned char*>(scene.materials.data()));
    return b;
  });
}

void read_counts(Context::Impl& ctx, const cl::Buffer& state, StateCounts* counts,
                 std::vector<cl::Event>& reads) {
  static_assert(sizeof(StateCounts) == CLSHADE_STATE_LIST * sizeof(cl_uint), "state layout");
  cl_call([&] {
    reads.emplace_back();
    ctx.queue.enqueueReadBuffer(state, CL_FALSE, 0, sizeof(StateCounts), counts, nullptr,
                                &reads.back());
    return 0;
  });
}

PlainResult shade_plain(const PlainCall& call, const StageInputs& in, const StageOutputs& out) {
  Context::Impl& ctx = call.ctx;
  KernelArgs base;
  base.dispatch = call.scene.dispatch;
  base.frame = &call.scene.frame;
  base.lights = call.buffers.lights();
  base.materials = call.buffers.materials();
  cl::Buffer list_starts, list_lights;
  std::size_t granule = call.plan.granule();
  if (call.lists) {
    const bool cpu = ctx.info.is_cpu;
    auto list_buffer = [&](const std::vector<std::uint32_t>& v) {
      return cl_call([&] {
        return cl::Buffer(ctx.context,
                          CL_MEM_READ_ONLY | (cpu ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                          v.size() * sizeof(v[0]), const_cast<std::uint32_t*>(v.data()));
      });
    };
    list_starts = list_buffer(call.lists->starts);
    list_lights = list_buffer(call.lists->lights);
    base.tile_starts = list_starts();
    base.tile_lights = list_lights();
    while ((1u << base.dispatch.tile_shift) < call.tile_size) ++base.dispatch.tile_shift;
    // Chunks hold whole tiles, so that tile t is samples [t * size, (t + 1) * size) everywhere;
    // the work-items of a tile never straddle a chunk either.
    granule = std::max<std::size_t>(granule, call.tile_size);
  }
  Stager stager(ctx, call.plan, in, out, call.memory_budget_bytes, granule);
  const std::size_t chunks = stager.chunk_count();
  std::vector<KernelArgs> args(chunks, base);
  std::vector<cl::Buffer> states(chunks);
  std::vector<StateCounts> counts(chunks);
  std::vector<cl::Event> events, reads;
  for (std::size_t c = 0; c < chunks; ++c) {
    // Staging of chunk c happens on the host while the device works on chunk c - 1.
    stager.stage(c, args[c]);
    args[c].dispatch.tile_base = stager.chunk_first(c);
    states[c] = call_state(ctx, args[c].dispatch.count / call.plan.config.lanes);
    args[c].state = states[c]();
    events.push_back(enqueue_shading(ctx, call.program, call.plan, args[c]));
    read_counts(ctx, states[c], &counts[c], reads);
  }
  cl_call([&] {
    cl::Event::waitForEvents(reads);
    return 0;
  });
  PlainResult result;
  ProgramEntry* general = nullptr;  // built or loaded only when some work-item needs it
  for (std::size_t c = 0; c < chunks; ++c) {
    if (counts[c].general > 0) {
      if (!general) {
        const ReadyProgram r = ready_program(ctx, call.plan, KernelRole::General);
        store_in_background(ctx, call.plan, r, KernelRole::General);
        result.compile_seconds += r.seconds();
        general = r.entry;
      }
      events.push_back(
          enqueue_kernel(ctx, kernel_of(*general), call.plan, args[c], counts[c].general));
    }
    stager.read_back(c, events.back());
  }
  stager.finish();
  result.kernel_seconds = kernel_seconds(ctx, events);
  return result;
}

}  // namespace clshade
