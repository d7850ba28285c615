// Stage 4 of a shading call: the caller's arrays as device buffers, chunk by chunk. On CPU
// devices planar float inputs and float outputs are used in place (no copy); everything else
// (interleaved or rebased positions, half storage, double outputs) goes through host staging
// arrays that the Stager owns until the results are back.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "clshade/samples.hpp"
#include "context_impl.hpp"
#include "dispatch.hpp"
#include "plan.hpp"

namespace clshade {

struct StageInputs {
  const Samples* samples = nullptr;
  const std::uint8_t* mask = nullptr;  // replaces samples->mask (null: none)
  // Float positions rebased on the host: position - origin in double, then rounded.
  bool rebase = false;
  std::array<double, 3> origin{0, 0, 0};
};

struct StageOutputs {
  float* rgb = nullptr;
  float* ambient = nullptr;
  float* diffuse = nullptr;
  float* specular = nullptr;
  double* rgb_double = nullptr;  // the reference precision's beauty
};

// Chunks hold a multiple of the plan's lanes: the kernels take only whole work-items. The last
// samples of a call that do not fill one, if any, form a chunk of their own, staged into a
// work-item's worth of host memory with the last sample repeated, and copied back.
class Stager {
 public:
  // `granule`: chunks hold a multiple of this many samples (work-groups, culling tiles).
  Stager(Context::Impl& ctx, const Plan& plan, const StageInputs& in, const StageOutputs& out,
         std::size_t memory_budget_bytes, std::size_t granule);
  ~Stager();
  Stager(const Stager&) = delete;
  Stager& operator=(const Stager&) = delete;

  std::size_t chunk_count() const { return specs_.size(); }
  // The chunk's first sample and the samples it shades on the device (a whole number of
  // work-items; a padded chunk's extra lanes repeat its last sample).
  std::size_t chunk_first(std::size_t c) const { return specs_[c].first; }
  std::size_t chunk_device_size(std::size_t c) const;

  // Stages chunk c (in order) and fills the sample and output buffers of `args`.
  void stage(std::size_t c, KernelArgs& args);
  // Enqueues chunk c's read-back after its kernel.
  void read_back(std::size_t c, const cl::Event& kernel);
  // Waits for every command and makes the results visible in the caller's arrays.
  void finish();

 private:
  struct Chunk;
  struct Spec {
    std::size_t first = 0, count = 0;  // the caller's samples the chunk owns
    bool padded = false;
  };
  Context::Impl& ctx_;
  const Plan& plan_;
  StageInputs in_;
  StageOutputs out_;
  std::size_t n_ = 0;
  std::vector<Spec> specs_;
  bool half_ = false, dbl_ = false, direct_in_ = false, direct_out_ = false;
  bool reuse_planes_ = false;  // the one whole chunk stages into Context::Impl::staging_planes
  std::vector<std::unique_ptr<Chunk>> staged_;
  cl::Buffer scratch(int slot, std::size_t bytes, cl_mem_flags flags);
  // m halves of host staging for chunk c: `kept` (the Context's, reused between calls) when the
  // call is one whole chunk, else the chunk's own `own`.
  cl_half* half_array(std::size_t c, std::vector<cl_half>& own, std::vector<cl_half>& kept,
                      std::size_t m);
  float* plane(std::size_t c, int p, std::size_t m);  // chunk c's float staging array p
  cl::Buffer read_only(const void* p, std::size_t bytes, bool in_place) const;
  void stage_vec3(std::size_t c, int a);
  void stage_indices(std::size_t c);
  void stage_outputs(std::size_t c);
};

}  // namespace clshade
