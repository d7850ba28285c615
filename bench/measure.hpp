// The measurements: clshade's modes (modes.cpp) and the peers (peers/run.cpp) on one workload.
// Every measurement is prepared first (program builds), then the runs go round-robin over all
// of them, warm-up rounds first: on a shared machine the load drifts over a minute, and
// interleaving spreads that drift evenly instead of penalising whichever mode ran last.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accuracy.hpp"
#include "bench_scene.hpp"
#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
#include "options.hpp"
#include "report.hpp"
#include "timing.hpp"

namespace clshade::bench {

// The kernel time of a call. The bench's Contexts are clshade's own, whose queues profile; a
// call without it would make every throughput figure meaningless, so it is an error.
double kernel_seconds(const ShadeStats& stats);

// Output arrays shared by all measurements: each checks its accuracy right after its last run,
// before the next one overwrites them, so memory stays flat with the number of modes.
struct SharedOutputs {
  std::vector<float> rgb_float;    // 3 per sample
  std::vector<double> rgb_double;  // 3 per sample
  // With --cull-threshold: the unculled outputs the culled ones are compared with.
  std::vector<float> unculled_float;
  std::vector<double> unculled_double;
};

struct Workload {
  const Scene& scene;
  const BenchSamples& samples;
  std::size_t peer_samples;  // the subset the slow peers are timed on
  const AccuracyChecker& checker;
  std::string device;  // selector, for the fresh Context of the warm-build measurement
  SharedOutputs& outputs;
  // --cull-threshold: clshade's measurements shade culled at this threshold, and unculled in
  // the same rounds.
  std::optional<double> cull_threshold;
  unsigned cull_tile_size = 0;
};

class Measurement {
 public:
  virtual ~Measurement() = default;
  virtual std::string name() const = 0;
  // Builds and anything else that must not fall into a timed run; throws on failure.
  virtual void prepare() {}
  // One run; `timed` runs are recorded, the `last` one's outputs are checked.
  virtual void run(bool timed, bool last) = 0;
  // The row, without the derived rates (derive_rates fills those).
  virtual Result result() const = 0;
};

// A clshade mode in the shape the library picks (`shape` Auto: the row "clshade <mode>", with
// cold and warm build times) or in a forced shape ("clshade <mode> <shape>-shape").
std::unique_ptr<Measurement> make_clshade_measurement(Context& context, const Workload& w,
                                                      const Mode& mode, KernelShape shape);
// The shape a prepared Auto measurement ran in ("vector" or "scalar").
std::string picked_shape(const Measurement& auto_measurement);

// The scalar reference, scalar float, OpenMP and naive-kernel peers.
std::vector<std::unique_ptr<Measurement>> make_peer_measurements(Context& context,
                                                                 const Workload& w);

// The scalar reference peer's name, which the targets refer to.
extern const char* const kScalarReferencePeer;

}  // namespace clshade::bench
