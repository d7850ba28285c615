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
#include <string>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"

namespace clshade {

// A shading program's two kernels (kernels/shade.cl): `shade` takes the work-items of one
// material with every light at an ordinary distance and lists the others for `shade_general`.
struct ShadingKernels {
  cl::Kernel plain, general;
};

struct Context::Impl {
  cl::Context context;
  cl::Device device;
  cl::CommandQueue queue;
  DeviceInfo info;
  bool profiling = false;  // the queue records event times
  // Programs keyed by the disk cache's key text (device, driver, source hash, options); see
  // program_cache.cpp.
  std::map<std::string, cl::Program> programs;
  // The shading kernels of each of those programs, created once (dispatch.cpp).
  std::map<cl_program, ShadingKernels> kernels;
  // Device buffers kept between shade() calls, by slot: a fresh buffer's pages are faulted in
  // by the kernel that first writes them, which on CPU devices cost as much as the shading.
  std::map<int, cl::Buffer> scratch;
};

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
