// Choosing an OpenCL device. This header does not need the OpenCL headers.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace clshade {

struct DeviceInfo {
  std::size_t platform_index = 0;
  std::size_t device_index = 0;
  std::string platform_name;
  std::string device_name;
  std::string driver_version;
  std::string device_version;    // e.g. "OpenCL 3.0 PoCL ..."
  std::string opencl_c_version;  // e.g. "OpenCL C 1.2 PoCL"
  bool is_gpu = false;
  bool is_cpu = false;
  bool has_fp64 = false;
  unsigned compute_units = 0;
  unsigned preferred_vector_width_float = 1;
  unsigned native_vector_width_float = 1;
  std::size_t max_work_group_size = 1;
  std::size_t global_memory_bytes = 0;
  std::size_t max_alloc_bytes = 0;

  // "platform 0 device 0: Portable Computing Language / pthread-..."
  std::string describe() const;
};

// Every device of every platform, in platform then device order. Throws DeviceError when no
// OpenCL platform is installed (the message says how to install PoCL).
std::vector<DeviceInfo> list_devices();

// The device `selector` picks; an empty selector reads CLSHADE_DEVICE, and when that is unset
// too, the first GPU, else the first CPU device, else the first device.
// Selector forms: "P:D" (platform and device index), "gpu", "cpu", or a case-insensitive
// substring of "<platform name> <device name>". Throws DeviceError when nothing matches.
DeviceInfo select_device(const std::string& selector = "");

// An OpenCL context and in-order queue on one device, with the programs built for it. A
// handle, as cl::Context is: copies share the same context, queue and programs, and the last one
// releases them, so a Shader can never outlive its Context. A moved-from Context is empty, and
// any use of it throws Error. A Context may be used from several threads: calls that shade on it
// run one at a time, in the order they take its lock.
// The background builder (clshade-builder, see Context::start_background_builder) that the
// library runs when CLSHADE_BUILDER is unset: the one set here, else the one where the library's
// install put it, else the one of the build tree; "" when none of them is there. A package that
// carries the helper somewhere else (a relocated install, the Python wheel) names it here, once
// at start-up. Throws InputError when `path` is not an executable file; an empty path goes back
// to the default places.
void set_background_builder_path(const std::string& path);
// The helper the library would run now: the path CLSHADE_BUILDER names, "" where it says
// "thread" or "wait", else the one above ("" when there is none).
std::string background_builder_path();

class Context {
 public:
  explicit Context(const std::string& selector = "");
  ~Context();
  Context(const Context&);
  Context& operator=(const Context&);
  Context(Context&&) noexcept;
  Context& operator=(Context&&) noexcept;

  // Throws Error when the Context is empty (moved from).
  const DeviceInfo& device() const;
  // False for a moved-from Context.
  bool valid() const { return impl_ != nullptr; }

  // Starts the background builder for this Context's device now (the clshade-builder helper
  // that builds specialised programs while calls shade with the generic kernel, see
  // ShadeOptions::specialise), rather than at the first build that needs it, and keeps it for
  // the rest of this process's life instead of letting it go after a minute without work. The
  // helper opens the device and makes the driver's first compile of a process, which costs more
  // than every later one (on PoCL 3.1 a one-line kernel's first build took 1.1 s on a 2-core
  // AMD EPYC Zen 1, the next 0.32 s), ahead of the first new feature set. For interactive
  // applications that meet new feature sets as they run: once, at start-up. Calling it again
  // does nothing more. Waits up to `wait_seconds` (0: not at all) for the helper to finish its
  // start-up, and returns whether it has. Returns false at once where background builds do not
  // go to a helper (CLSHADE_BUILDER=thread or wait, no helper installed, no disk cache).
  // Throws InputError for a negative or non-finite wait, Error for an empty Context.
  bool start_background_builder(double wait_seconds = 0) const;

  struct Impl;

 private:
  explicit Context(std::shared_ptr<Impl> impl);
  friend Impl& context_impl(const Context& context);
  friend Context make_context(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace clshade
