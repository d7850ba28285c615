// The measurements: clshade's modes (modes.cpp) and the peers (peers/run.cpp) on one workload.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
#include "options.hpp"
#include "report.hpp"
#include "roofline.hpp"
#include "timing.hpp"

namespace clshade::bench {

struct Workload {
  const Scene& scene;
  const BenchSamples& samples;
  std::size_t peer_samples;  // the subset the slow peers are timed on
  const AccuracyChecker& checker;
  int repetitions;
  int warmup;
  std::string device;  // selector, for the fresh Context of the warm-build measurement
  Progress& progress;
};

// The progress steps of one mode (both shapes) and of all peers.
std::size_t mode_steps(int repetitions, int warmup);
std::size_t peer_steps(int repetitions, int warmup);

// A clshade mode in the shape the library picks (`shape` Auto: the row "clshade <mode>", with
// cold and warm build times) or in a forced shape ("clshade <mode> <shape>-shape").
// `output_hash` receives a hash of the outputs, to tell whether two modes computed the same.
Result run_clshade_mode(Context& context, const Workload& w, const Mode& mode, KernelShape shape,
                        std::uint64_t* output_hash);

// Every peer; rows whose peer failed carry the error.
std::vector<Result> run_peers(Context& context, const Workload& w);

// The scalar reference peer's name, which the targets refer to.
extern const char* const kScalarReferencePeer;

// Fills the rates, the roofline percentage and nothing else, from the median kernel time.
void derive_rates(Result& r, std::size_t samples, unsigned lights, double flops_per_sample,
                  double flops_per_sample_light, const Roofline& roofline);

}  // namespace clshade::bench
