// What a Context holds; shared by device.cpp, program_cache.cpp and shader.cpp.
#pragma once

// The bindings' settings, the same for every file that includes them (the library sets them
// on its command line too).
#ifndef CL_HPP_ENABLE_EXCEPTIONS
#define CL_HPP_ENABLE_EXCEPTIONS
#endif
#ifndef CL_HPP_TARGET_OPENCL_VERSION
#define CL_HPP_TARGET_OPENCL_VERSION 120
#endif
#ifndef CL_HPP_MINIMUM_OPENCL_VERSION
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#endif

#include <CL/opencl.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"

namespace clshade {

// A program the Context holds, each with one kernel (kernels/shade.cl, shade_general.cl or
// validate_samples.cl), and what has been done with it: drivers such as PoCL compile a kernel's
// work-group function at its first launch, and a program binary read before that launch would
// not hold it.
struct ProgramEntry {
  std::string key;          // the disk cache's key text
  std::string kernel_name;  // the entry file's name without ".cl"
  cl::Program program;
  std::optional<cl::Kernel> kernel;  // created at the first launch, kept with the program
  bool launched = false;
  bool built_here = false;  // compiled from source in this Context, not yet stored on disk
};

class BackgroundBuilds;

struct Context::Impl {
  Impl();  // background.cpp, which knows BackgroundBuilds
  ~Impl();
  // Held for the whole of a call that uses the queue, the programs or the scratch buffers: a
  // Context may be shared between threads, its OpenCL objects may not.
  std::recursive_mutex mutex;
  cl::Context context;
  cl::Device device;
  cl::CommandQueue queue;
  DeviceInfo info;
  bool profiling = false;  // the queue records event times
  // Programs keyed by the disk cache's key text (device, driver, source hash, options); see
  // program_cache.cpp.
  std::map<std::string, ProgramEntry> programs;
  // Device buffers kept between shade() calls, by slot: a fresh buffer's pages are faulted in
  // by the kernel that first writes them, which on CPU devices cost as much as the shading.
  std::map<int, cl::Buffer> scratch;
  // Host staging arrays of a one-chunk call's float inputs (interleaved or rebased), kept
  // between calls for the same reason (stage.cpp).
  std::vector<float> staging_planes[6];
  // The same for half storage: its six input planes and the halves read back of each output.
  std::vector<cl_half> staging_half_planes[6];
  std::vector<cl_half> staging_half_out[4];
  // Programs being built in the background (background.hpp); last, so that it goes first.
  std::unique_ptr<BackgroundBuilds> builds;
};

// The state behind a Context; throws Error for an empty (moved-from) one.
Context::Impl& context_impl(const Context& context);
Context make_context(std::shared_ptr<Context::Impl> impl);

// Fills a DeviceInfo from an OpenCL device.
DeviceInfo describe_device(const cl::Device& device, std::size_t platform_index,
                           std::size_t device_index);

// Runs `f`, turning the bindings' cl::Error into clshade::OpenCLError.
template <typename F>
auto cl_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const cl::Error& e) {
    throw OpenCLError(e.what(), e.err());
  }
}

}  // namespace clshade
