#include "opencl_util.hpp"

#include <chrono>
#include <random>

#include "bench_kernels.hpp"
#include "clshade/opencl_interop.hpp"
#include "timing.hpp"

namespace clshade::bench {

ClHandles cl_handles(Context& context) {
  return cl_checked([&] {
    ClHandles h;
    h.context = cl::Context(opencl_context(context), true);
    h.queue = cl::CommandQueue(opencl_queue(context), true);
    h.device = h.queue.getInfo<CL_QUEUE_DEVICE>();
    return h;
  });
}

const char* bench_kernel_source(const std::string& name) {
  for (const auto& f : embedded::bench_kernels)
    if (name == f.name) return f.text;
  throw Error("bench kernel '" + name + "' is not embedded");
}

cl::Program build_program(const ClHandles& cl, const std::string& source,
                          const std::string& options, double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  cl::Program program = cl_checked([&] { return cl::Program(cl.context, source); });
  try {
    program.build(std::vector<cl::Device>{cl.device}, options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(cl.device);
    } catch (const cl::Error&) {
    }
    throw OpenCLError("clBuildProgram", e.err(), log, options);
  }
  if (seconds) *seconds = seconds_since(t0);
  return program;
}

unsigned random_nonce() {
  std::random_device rd;
  std::mt19937 gen(
      rd() ^ static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::uniform_int_distribution<unsigned> d(1u, 0xffffffffu);
  return d(gen);
}

double event_seconds(const cl::Event& e) {
  return 1e-9 * static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                    e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
}

}  // namespace clshade::bench
