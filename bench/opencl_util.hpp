// The bench's own OpenCL work (the naive peer and the roofline) goes through the C++ bindings
// on the clshade Context's context and queue.
#pragma once

#include <CL/opencl.hpp>
#include <string>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"

namespace clshade::bench {

struct ClHandles {
  cl::Context context;
  cl::Device device;
  cl::CommandQueue queue;
};
ClHandles cl_handles(Context& context);

// The named file from bench/'s embedded kernels.
const char* bench_kernel_source(const std::string& name);

// Builds `source`; OpenCLError with the build log on failure. Returns the build's seconds.
cl::Program build_program(const ClHandles& cl, const std::string& source,
                          const std::string& options, double* seconds);

// A fresh nonzero value for a -D define that makes a build miss every program cache.
unsigned random_nonce();

// Seconds between an event's start and end; the clshade queue records profiling.
double event_seconds(const cl::Event& e);

// Runs `f`, turning the bindings' cl::Error into clshade::OpenCLError.
template <typename F>
auto cl_checked(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const cl::Error& e) {
    throw OpenCLError(e.what(), e.err());
  }
}

}  // namespace clshade::bench
