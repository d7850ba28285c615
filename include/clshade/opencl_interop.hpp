// Sharing OpenCL objects with clshade: adopt your own context and queue, and shade buffers that
// stay on the device, blocking or in your own command stream. This is the only public header
// that needs the OpenCL headers; it works before or after <CL/opencl.hpp>.
#pragma once

// The OpenCL headers' target version: yours when you set it (or set CL_HPP_TARGET_OPENCL_VERSION
// for the C++ bindings), else their own default, without their warning. clshade needs 1.2.
#ifndef CL_TARGET_OPENCL_VERSION
#ifdef CL_HPP_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION CL_HPP_TARGET_OPENCL_VERSION
#else
#define CL_TARGET_OPENCL_VERSION 300
#endif
#endif
#if CL_TARGET_OPENCL_VERSION < 120
#error "clshade/opencl_interop.hpp needs CL_TARGET_OPENCL_VERSION 120 or later (OpenCL 1.2)"
#endif
#include <CL/cl.h>

#include <cstddef>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/shader.hpp"

namespace clshade {

// Wraps an existing context, device and queue (retained, released when the last copy of the
// Context goes). Throws InputError unless the device belongs to the context and the queue to
// both, and the queue runs its commands in order. Kernel times are measured only when the queue
// was created with CL_QUEUE_PROFILING_ENABLE (ShadeStats::kernel_seconds is absent otherwise).
Context adopt_opencl(cl_context context, cl_device_id device, cl_command_queue queue);

cl_context opencl_context(const Context& context);
cl_command_queue opencl_queue(const Context& context);

// A device buffer: a cl_mem, or anything whose operator() gives one (cl::Buffer, say).
struct DeviceBuffer {
  cl_mem mem = nullptr;
  DeviceBuffer() = default;
  DeviceBuffer(cl_mem m) : mem(m) {}  // NOLINT: implicit by design
  template <typename B, typename = std::enable_if_t<std::is_same_v<
                            std::decay_t<decltype(std::declval<const B&>()())>, cl_mem>>>
  DeviceBuffer(const B& b) : mem(b()) {}  // NOLINT: implicit by design
  explicit operator bool() const { return mem != nullptr; }
};

// Device-resident samples: six planar float arrays of `count` floats each, optional uint32
// material indices and an optional uchar mask (0 = background). Every buffer must belong to the
// shader's context and hold `count` elements; shade_device checks both before enqueuing.
struct DeviceSamples {
  std::size_t count = 0;
  DeviceBuffer px, py, pz;
  DeviceBuffer nx, ny, nz;
  DeviceBuffer material_u32;
  DeviceBuffer mask;
};

// Device-resident outputs: interleaved RGB, 3 values per sample, float32 (double for
// Precision::Reference); the separate terms are optional.
struct DeviceOutputs {
  DeviceBuffer rgb;
  DeviceBuffer ambient, diffuse, specular;
};

// A shading call in flight on the context's queue (enqueue_shade). It holds the Context, so the
// queue and the programs outlive the Shader and the caller's copies. Dropping it unwaited leaves
// the commands to complete on their own (the outputs are written all the same) and reports
// nothing.
class PendingShade {
 public:
  PendingShade();
  ~PendingShade();
  PendingShade(PendingShade&&) noexcept;
  PendingShade& operator=(PendingShade&&) noexcept;
  PendingShade(const PendingShade&) = delete;
  PendingShade& operator=(const PendingShade&) = delete;

  // Completes when every output is written (or, for rejected samples, when nothing will be).
  // Owned by the PendingShade: retain it to keep it longer. Null after wait().
  cl_event event() const;
  // Waits, then reports: throws InputError when the samples were rejected (a NaN or infinite
  // position or normal under NonFinitePolicy::Reject, with the count and the first index; no
  // output was written). Call it once.
  ShadeStats wait();

  struct State;

 private:
  explicit PendingShade(std::unique_ptr<State> state);
  friend PendingShade make_pending_shade(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Enqueues the shading of `samples` into `out` on the shader's queue, after `wait_list` (events
// of the shader's context), and returns at once. The buffers' contexts and sizes, the wait list
// and the options are checked before anything is enqueued (InputError). The buffers stay the
// caller's: clshade keeps no reference to them past the call (OpenCL itself keeps a released
// buffer until the commands that use it have finished). The samples' finiteness is checked on the
// device, before shading: NonFinitePolicy::Reject then shades nothing and PendingShade::wait()
// throws; ShadeAsZero shades those samples as 0 and counts them. Material indices are clamped to
// the table on the device (no out-of-bounds read); they are not validated.
PendingShade enqueue_shade(const Shader& shader, const Scene& scene, const DeviceSamples& samples,
                           const DeviceOutputs& out, const ShadeOptions& options = {},
                           const std::vector<cl_event>& wait_list = {});

// The same with a wait list of the C++ bindings' events (std::vector<cl::Event>, or of anything
// whose operator() gives a cl_event).
template <typename Event, typename = std::enable_if_t<std::is_same_v<
                              std::decay_t<decltype(std::declval<const Event&>()())>, cl_event>>>
PendingShade enqueue_shade(const Shader& shader, const Scene& scene, const DeviceSamples& samples,
                           const DeviceOutputs& out, const ShadeOptions& options,
                           const std::vector<Event>& wait_list) {
  std::vector<cl_event> events;
  events.reserve(wait_list.size());
  for (const Event& e : wait_list) events.push_back(e());
  return enqueue_shade(shader, scene, samples, out, options, events);
}

// enqueue_shade, then wait().
ShadeStats shade_device(const Shader& shader, const Scene& scene, const DeviceSamples& samples,
                        const DeviceOutputs& out, const ShadeOptions& options = {});

}  // namespace clshade
