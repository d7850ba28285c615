// clshade-bench --specialisation's measurements: a row's timed frames, what its programs cost to
// obtain (a cold build, a disk-cache load, a hit in the Context), Specialise::WhenReady's switch.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/clshade.hpp"
#include "measure.hpp"
#include "report.hpp"

namespace clshade::bench {

// One row's timed frames: the whole sample set through Shader::shade on the run's Context.
class FrameRuns {
 public:
  FrameRuns(Context& context, const Scene& scene, const BenchSamples& samples,
            const AccuracyChecker& checker, SharedOutputs& outputs, const ShadeOptions& o,
            bool dbl);

  // One frame; `timed` ones are recorded, the `last` one's outputs checked into `r`.
  void run(bool timed, bool last, Result& r);

  // One per timed round, in round order.
  const std::vector<double>& kernel_times() const { return kernel_; }

  void summarise(Result& r) const;

 private:
  Shader shader_;
  const Scene& scene_;
  const BenchSamples& samples_;
  const AccuracyChecker& checker_;
  SharedOutputs& outputs_;
  ShadeOptions options_;
  bool dbl_;
  std::vector<double> kernel_, total_;
};

// A small call that builds and first dispatches shade: one work-group of the widest vector
// shape, so that it meets the same kernel at the same local size as the full frames do.
class Probe {
 public:
  Probe(const BenchSamples& samples, bool dbl);
  // The wall time of one shade of the probe.
  double shade(Shader& shader, const Scene& scene, const ShadeOptions& o) const;
  // What the first dispatch costs beyond the next one: the driver's compile of the kernels for
  // their local size, on PoCL.
  double first_dispatch_extra(Shader& shader, const Scene& scene, const ShadeOptions& o) const;

 private:
  std::size_t n_;
  Samples samples_;
  std::vector<float> f_;
  std::vector<double> d_;
  Outputs out_;
};

struct BuildTimes {
  double cold = 0.0, cold_first_dispatch = 0.0;
  // The cold build's two steps (PrepareStats): the driver's build from source, and the compile
  // the driver does at the kernel's first launch.
  double cold_compile = 0.0, cold_first_launch = 0.0;
  double warm_disk = 0.0, warm_disk_max = 0.0, warm_disk_first_dispatch = 0.0;
  double memory = 0.0;
  std::vector<std::string> notes;
};

// The three ways a program is obtained, in the order a user meets them, on `shader` and on
// fresh Contexts of `device`. Leaves the program in the disk cache and in the shader's Context.
BuildTimes measure_builds(Shader& shader, const std::string& device, const Scene& scene,
                          const Probe& probe, const ShadeOptions& o);
// The row's build keys and notes.
void apply_builds(Result& r, const BuildTimes& b);

// Specialise::WhenReady as a new process meets a new feature set: a fresh Context, the generic
// programs in the disk cache (measure_builds stored them), the scene's specialised program new
// to every cache (a build nonce). A small call first, then frames of every sample back to back
// until the specialised kernel shades one, then a few more. None when WhenReady keeps the scene
// on the generic kernel (a scene without lights).
std::optional<Result::Tiering> measure_tiering(const std::string& device, const Scene& scene,
                                               const BenchSamples& samples, const Probe& probe,
                                               ShadeOptions o, bool dbl);

}  // namespace clshade::bench
