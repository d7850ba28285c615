// Shading sample buffers on the device.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "clshade/context.hpp"
#include "clshade/samples.hpp"
#include "clshade/scene.hpp"

namespace clshade {

enum class Precision {
  Reference,  // double precision on the device (needs cl_khr_fp64)
  Precise,    // float32 with accurate transcendental functions (the default)
  Fast,       // float32 with cheaper approximations
};

// How samples map to work-items. Auto picks Vector on CPU devices and Scalar elsewhere.
enum class KernelShape {
  Auto,
  Vector,  // several samples per work-item in vector registers (CPU SIMD)
  Scalar,  // one sample per work-item (GPUs: coalesced loads)
};

// What to do with samples whose position or normal is NaN or infinite (masked-out samples are
// never looked at).
enum class NonFinitePolicy {
  Reject,       // throw InputError with the count and the first index; nothing is written
  ShadeAsZero,  // output 0 for those samples and count them in ShadeStats::nonfinite_samples
};

// Where sample positions are measured from (large world coordinates, docs/NUMERICS.md).
enum class OriginMode {
  None,   // positions are world coordinates, used as they are
  Given,  // positions are relative to ShadeOptions::origin, a world point held in double
  Auto,   // positions are world coordinates; the library rebases samples, eye and lights on the
          // centre of the samples' bounding box, in double, before rounding to float
};

// A specialised kernel contains only what the scene uses (light kinds, attenuation forms,
// cones, the specular model, integer shininess): a new feature set costs a build, new light or
// material values never do. The generic kernel branches at run time and is built once per
// precision and shape. Both give the same bits for every sample (docs/API.md).
enum class Specialise {
  Never,      // always the generic kernel: scenes whose feature set changes every frame
  WhenReady,  // the specialised kernel once it is built, the generic one until then; the build
              // runs in the background and no call waits for it (the default). A scene without
              // lights has nothing to specialise and stays on the generic kernel
  Always,     // the specialised kernel, built first if need be: a call may wait for a compile
};

struct ShadeOptions {
  Precision precision = Precision::Precise;
  KernelShape shape = KernelShape::Auto;
  // Samples per work-item of the vector shape: 0 lets the library choose from the device's
  // float vector width (16 on AVX2, 32 on AVX-512, at most the cull tile); otherwise 2, 4, 8,
  // 16, or 32 (two blocks of 16, evaluated side by side in the light loop).
  unsigned vector_width = 0;
  // Store positions, normals and outputs as 16-bit halves on the device (vload_half /
  // vstore_half, no cl_khr_fp16 needed): half the bytes moved, about 3 significant digits.
  // Float32 precisions only.
  bool half_storage = false;
  // Largest device memory one dispatch may use for sample and output buffers; larger inputs are
  // shaded in chunks (identical results). 0: a quarter of the device's largest allocation.
  std::size_t memory_budget_bytes = 0;
  // Non-zero: a distinct program build that bypasses every cache (for measuring cold builds).
  unsigned build_nonce = 0;
  // Whether to shade with a kernel compiled for what the scene uses (Specialise says when each
  // choice fits). The results are the same bits either way.
  Specialise specialise = Specialise::WhenReady;
  NonFinitePolicy nonfinite = NonFinitePolicy::Reject;
  OriginMode origin_mode = OriginMode::None;
  std::array<double, 3> origin{0.0, 0.0, 0.0};  // OriginMode::Given

  // Light culling (docs/CULLING.md). Negative (the default): every sample evaluates every
  // light; NaN and infinities are InputErrors. T >= 0: samples are grouped into spatial tiles and
  // each tile evaluates only its own list of lights. A light is left out of a tile when its `range`
  // misses the tile (exact), and, for T > 0, when the summed upper bounds of the lights left out
  // stay within T per colour channel, in output units. Every output channel then differs from the
  // unculled result by at most T plus the precision mode's own bound. T = 0 leaves out only lights
  // beyond their range; without ranges it is the unculled path, bit for bit.
  double cull_threshold = -1.0;
  // Samples per tile: a power of two in [16, 4096]; 0 picks 256.
  unsigned cull_tile_size = 0;
  // Samples form a row-major image of this width (a G-buffer): tiles are screen tiles. 0: an
  // arbitrary sample set, tiled in Morton order of the positions.
  std::size_t image_width = 0;
  // Also bound each tile's normals by a cone, so lights behind every sample of a tile (and
  // without an ambient colour) are left out, for T > 0.
  bool cull_normal_cone = true;
};

struct ShadeStats {
  std::size_t samples = 0;
  std::size_t lights = 0;
  // Device time of the shading kernels, from event profiling; absent when the queue cannot
  // profile (an adopted queue created without CL_QUEUE_PROFILING_ENABLE).
  std::optional<double> kernel_seconds;
  double total_seconds = 0.0;  // wall time of shade(), transfers included
  unsigned vector_width = 1;   // samples per work-item that were used
  // Whether the scene's specialised kernel shaded (ShadeOptions::specialise): false for the
  // generic kernel, which Specialise::WhenReady uses while the specialised one builds.
  bool specialised = false;
  // Time this call spent getting its program ready: a build or a load from the on-disk cache,
  // and the driver's compile at a kernel's first launch; 0 when everything was ready (after
  // Shader::prepare, say).
  double build_seconds = 0.0;
  std::size_t nonfinite_samples = 0;  // samples shaded as 0 under NonFinitePolicy::ShadeAsZero

  // Culling (ShadeOptions::cull_threshold >= 0); without it tiles is 0, cull_bound 0 and
  // mean_lights the scene's light count.
  std::size_t tiles = 0;      // tiles the shaded samples were grouped into
  double mean_lights = 0.0;   // lights evaluated per shaded sample, on average
  double cull_bound = 0.0;    // largest summed upper bound of the lights a tile left out,
                              // per colour channel (<= cull_threshold)
  double cull_seconds = 0.0;  // tiling and light-list construction (in total_seconds)
};

// What Shader::prepare did to get a call's programs ready: the scene's (plain) kernel, and the
// shared general and validation kernels, which are built once per precision and shape.
struct PrepareStats {
  enum class Source {
    Memory,  // already in the Context
    Disk,    // loaded from the on-disk program cache
    Built,   // compiled from source
  };
  Source source = Source::Memory;     // where the scene's kernel came from
  double seconds = 0.0;               // the whole preparation, the three below included
  double build_seconds = 0.0;         // the build from source, or the load from the disk cache
  double first_launch_seconds = 0.0;  // the driver's compile at the kernels' first launch
  double store_seconds = 0.0;         // writing the program to the disk cache
  bool stored = false;                // written to the on-disk cache (with its compiled kernels)
};

class Shader {
 public:
  // Shares ownership of `context` (a handle): the Shader stays valid whatever becomes of the
  // caller's copy. Throws Error for an empty (moved-from) Context.
  explicit Shader(const Context& context);

  // Shades every sample into `out`. Throws InputError for bad samples (mismatched lengths, an
  // output array too short, a material index beyond the scene's table, non-finite positions or
  // normals) before anything is written to `out`.
  ShadeStats shade(const Scene& scene, const Samples& samples, const Outputs& out,
                   const ShadeOptions& options = {}) const;

  // Builds (or loads from the caches) the program that shade() would use for this scene and
  // these options, launches it once on nothing so that the driver compiles what it compiles at
  // a first launch, and stores it in the on-disk cache: the first frame after it compiles
  // nothing.
  PrepareStats prepare(const Scene& scene, const ShadeOptions& options = {}) const;

  // The OpenCL build options of the kernel a call with this scene and these options compiles
  // (the specialised one unless Specialise::Never): what the program caches key on, for tools
  // and diagnostics. Scenes with the same options share one program.
  std::string kernel_options(const Scene& scene, const ShadeOptions& options = {}) const;

  const Context& context() const { return context_; }

 private:
  Context context_;
};

const char* to_string(Precision precision);
const char* to_string(KernelShape shape);
const char* to_string(Specialise specialise);
// Parses "reference", "precise", "fast" (and the shape and policy names: "auto", "vector",
// "scalar"; "never", "when-ready", "always"); throws InputError otherwise.
Precision parse_precision(const std::string& name);
KernelShape parse_kernel_shape(const std::string& name);
Specialise parse_specialise(const std::string& name);

}  // namespace clshade
