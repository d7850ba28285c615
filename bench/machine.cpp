#include "machine.hpp"

#include <chrono>
#include <exception>
#include <fstream>
#include <thread>
#include <vector>

#include "clshade/reference.hpp"
#include "timing.hpp"

namespace clshade::bench {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    return line.substr(line.find_first_not_of(" \t", colon + 1));
  }
  return "unknown";
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1.0;
  in >> one;
  return one;
}

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.find_first_of(" \t\"'") != std::string::npos) a = "'" + a + "'";
    s += (i ? " " : "") + a;
  }
  return s;
}

nlohmann::ordered_json device_json(const DeviceInfo& d) {
  nlohmann::ordered_json j;
  j["description"] = d.describe();
  j["platform"] = d.platform_name;
  j["name"] = d.device_name;
  j["driver_version"] = d.driver_version;
  j["device_version"] = d.device_version;
  j["opencl_c_version"] = d.opencl_c_version;
  j["compute_units"] = d.compute_units;
  j["has_fp64"] = d.has_fp64;
  j["preferred_vector_width_float"] = d.preferred_vector_width_float;
  j["global_memory_bytes"] = d.global_memory_bytes;
  return j;
}

// The reference is one function of each sample alone, so splitting the samples over threads
// changes nothing in its output.
double compute_reference(const Scene& scene, const BenchSamples& samples, double* rgb,
                         unsigned threads) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = samples.count;
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  for (unsigned t = 0; t < threads; ++t) {
    const std::size_t first = n * t / threads, last = n * (t + 1) / threads;
    pool.emplace_back([&, t, first, last] {
      try {
        shade_reference(scene, samples.view(first, last - first), rgb + 3 * first);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  return seconds_since(t0);
}

}  // namespace clshade::bench
