#include <iostream>

#include "cli.hpp"
#include "clshade/context.hpp"

namespace clshade::cli {

namespace {
const char* kHelp =
    "usage: clshade devices\n"
    "Lists every OpenCL platform and device; `*` marks the one clshade uses by default\n"
    "(CLSHADE_DEVICE when set, else the first GPU, else the first CPU device).\n";
}

int run_devices(const std::vector<std::string>& argv) {
  Args args(argv, {}, {});
  if (args.help()) {
    std::cout << kHelp;
    return 0;
  }
  const auto devices = list_devices();
  const DeviceInfo chosen = select_device("");
  std::size_t last_platform = static_cast<std::size_t>(-1);
  for (const auto& d : devices) {
    if (d.platform_index != last_platform) {
      std::cout << "platform " << d.platform_index << ": " << d.platform_name << "\n";
      last_platform = d.platform_index;
    }
    const bool is_default =
        d.platform_index == chosen.platform_index && d.device_index == chosen.device_index;
    std::cout << (is_default ? "  * " : "    ") << d.platform_index << ":" << d.device_index << "  "
              << d.device_name << "  ["
              << (d.is_gpu   ? "GPU"
                  : d.is_cpu ? "CPU"
                             : "other")
              << ", " << d.compute_units << " compute units, " << d.opencl_c_version
              << (d.has_fp64 ? ", fp64" : "") << ", float vector width "
              << d.preferred_vector_width_float << ", driver " << d.driver_version << "]\n";
  }
  std::cout << "default: " << chosen.platform_index << ":" << chosen.device_index << "\n";
  return 0;
}

}  // namespace clshade::cli
