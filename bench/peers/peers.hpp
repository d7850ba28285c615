// The implementations clshade is compared with, each on the same samples and the same scene.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/scene.hpp"
#include "host_scene.hpp"

namespace clshade::bench {

struct PlanarSamples {
  std::size_t count = 0;
  const float *px, *py, *pz, *nx, *ny, *nz;
};

// One thread, float, one sample at a time (peers/scalar.cpp).
void shade_scalar_float(const HostScene& scene, const PlanarSamples& in, float* rgb);

// Every core through OpenMP, float, blocks of samples in SIMD lanes (peers/openmp.cpp).
void shade_openmp_float(const HostScene& scene, const PlanarSamples& in, float* rgb);
int openmp_threads();
// The compiler flags openmp.cpp was built with, for the report.
const char* openmp_flags();

// The kernel a user would write first (peers/naive.cl): one sample per work-item, a loop over
// the lights, float3, normalize and pow. Runs on the clshade context's device and queue.
class NaiveKernel {
 public:
  explicit NaiveKernel(Context& context);
  ~NaiveKernel();
  NaiveKernel(const NaiveKernel&) = delete;
  NaiveKernel& operator=(const NaiveKernel&) = delete;

  double build_seconds_cold() const { return build_cold_; }
  double build_seconds_warm() const { return build_warm_; }

  struct Timing {
    double kernel_seconds;      // event profiling of the kernel alone
    double end_to_end_seconds;  // buffers, upload, kernel, read-back
  };
  // Shades `in` into `rgb` (3 floats per sample).
  Timing run(const Scene& scene, const PlanarSamples& in, float* rgb);

 private:
  struct Impl;
  Impl* impl_;
  double build_cold_ = 0.0, build_warm_ = 0.0;
};

// The model as a Halide pipeline, JIT-compiled for the host (peers/halide_peer.cpp). It lives in
// a module of its own, clshade-bench-halide.so, built only where CMake found Halide
// (CLSHADE_BENCH_HAVE_HALIDE) and loaded with its own symbol scope: Debian's Halide uses LLVM 14
// and PoCL LLVM 15, and with both in the process's global scope PoCL's compiler calls into LLVM 14
// and crashes.
class HalidePeer {
 public:
  enum class Power {
    Pow,       // Halide::pow with the shininess a runtime Param<float>: any exponent
    Squaring,  // x^p by repeated squaring unrolled at definition time: integer shininess only
    FastPow,   // Halide::fast_pow, its polynomial approximation
  };
  // Whether `power` can shade a material of this shininess.
  static bool applicable(Power power, float shininess) {
    return power != Power::Squaring ||
           (shininess >= 0.0f && shininess == static_cast<float>(static_cast<long>(shininess)));
  }

  virtual ~HalidePeer() = default;
  // Shades `in` into `rgb` (3 floats per sample).
  virtual void run(const PlanarSamples& in, float* rgb) = 0;
  // The target the pipeline was compiled for, e.g. "x86-64-linux-avx-avx2-f16c-fma-sse41".
  virtual std::string target() const = 0;
};

// Loads the module (once) and defines and JIT-compiles the pipeline for `scene` and outputs of
// up to `samples` samples. Throws std::runtime_error when the module cannot be loaded or Halide
// fails.
std::unique_ptr<HalidePeer> make_halide_peer(const HostScene& scene, std::size_t samples,
                                             HalidePeer::Power power);
// The size of Halide's thread pool: HL_NUM_THREADS, else one thread per core.
int halide_threads();

// The Dr.Jit peer: peers/drjit_peer.py (embedded in the bench) run with an outside Python
// interpreter, one process per call (peers/drjit_runner.cpp). The scene and the samples go to
// the script through files in a temporary directory, written on the first run and removed with
// this object.
class DrJitPeer {
 public:
  // `python`: the interpreter (--python); `in` must outlive this object.
  DrJitPeer(std::string python, const HostScene& scene, const PlanarSamples& in);
  ~DrJitPeer();
  DrJitPeer(const DrJitPeer&) = delete;
  DrJitPeer& operator=(const DrJitPeer&) = delete;

  // Empty when the interpreter imports drjit and numpy and has Dr.Jit's LLVM backend; else why
  // not and how to get it. Asks the interpreter the first time only.
  const std::string& unavailable();

  struct Run {
    std::string skipped;                  // non-empty: the script found the variant not applicable
    std::vector<double> build_seconds;    // per warm-up: trace, compile or cache load, run
    std::vector<bool> kernel_cache_disk;  // per warm-up: the kernel came from the disk cache
    std::vector<double> kernel_seconds;   // per timed run: dr.eval + dr.sync_thread
    std::vector<double> trace_seconds;    // per timed run: the Python tracing before them
    std::vector<double> end_to_end_seconds;  // per timed run: numpy in, trace, eval, numpy out
    int threads = 0;                         // Dr.Jit's thread pool
    bool fast_math = false;                  // JitFlag.FastMath
    std::string versions;                    // "drjit X, numpy Y"
  };
  // One process: `warmup` untimed then `repetitions` timed evaluations of `variant` ("squaring"
  // or "pow"); with `rgb`, the last evaluation's output (3 floats per sample) lands there.
  // Throws std::runtime_error, with the script's stderr, when it fails.
  Run run(const std::string& variant, int warmup, int repetitions, float* rgb);

 private:
  void write_inputs();

  std::string python_;
  HostScene scene_;
  PlanarSamples in_;
  std::string dir_;
  bool probed_ = false;
  std::string unavailable_;
};

// What the peers need beyond the Workload.
struct PeerOptions {
  std::string python = "python3";  // --python: the Dr.Jit peer's interpreter
};

struct Workload;
class Measurement;
// make_peer_measurements (measure.hpp) with the options given instead of the defaults.
std::vector<std::unique_ptr<Measurement>> make_peer_measurements(Context& context,
                                                                 const Workload& w,
                                                                 const PeerOptions& options);

}  // namespace clshade::bench
