// What both bench modes record about the machine and the run, and the double reference they
// measure errors against.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "bench_scene.hpp"
#include "clshade/context.hpp"
#include "clshade/scene.hpp"

namespace clshade::bench {

// /proc/cpuinfo's model name, "unknown" when there is none.
std::string cpu_model();

// The 1-minute load average: on a shared machine it says how much the figures can be trusted.
double load_average();

// The command line as a shell would take it back (arguments with spaces or quotes quoted).
std::string command_line(int argc, char** argv);

nlohmann::ordered_json device_json(const DeviceInfo& d);

// clshade::shade_reference of every sample into `rgb` (3 doubles per sample) on `threads`
// threads; returns the wall time.
double compute_reference(const Scene& scene, const BenchSamples& samples, double* rgb,
                         unsigned threads);

}  // namespace clshade::bench
