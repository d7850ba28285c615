#include "driver_floor.hpp"

#include <chrono>
#include <string>
#include <vector>

#include "opencl_util.hpp"
#include "timing.hpp"

namespace clshade::bench {

DriverFloor measure_driver_floor(Context& context, int programs) {
  const ClHandles cl = cl_handles(context);
  const std::string source = bench_kernel_source("driver_floor.cl");
  constexpr std::size_t kItems = 64;
  std::vector<double> builds, launches;
  for (int i = 0; i < programs; ++i) {
    double build = 0.0;
    const cl::Program program =
        build_program(cl, source, "-DFLOOR_NONCE=" + std::to_string(random_nonce()) + "u", &build);
    const double launch = cl_checked([&] {
      cl::Buffer a(cl.context, CL_MEM_READ_WRITE, kItems * sizeof(float));
      cl::Kernel k(program, "driver_floor");
      k.setArg(0, a);
      const auto t0 = std::chrono::steady_clock::now();
      cl.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(kItems), cl::NDRange(kItems));
      cl.queue.finish();
      return seconds_since(t0);
    });
    builds.push_back(build);
    launches.push_back(launch);
  }
  DriverFloor f;
  f.programs = programs;
  if (programs > 0) {
    f.build_seconds = Summary::of(builds).median;
    f.first_launch_seconds = Summary::of(launches).median;
  }
  return f;
}

}  // namespace clshade::bench
