// clshade-bench's command line.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"

namespace clshade::bench {

// Bad usage: exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Mode {
  std::string name;  // "reference", "precise", "fast", "precise+half", "fast+half"
  Precision precision;
  bool half_storage;
};

struct Options {
  std::size_t samples = 4194304;
  LightMix lights;  // point=8
  float shininess = 32.0f;
  SpecularModel specular_model = SpecularModel::Phong;
  std::vector<Mode> modes;  // every mode unless --precision narrows it
  std::string device;
  std::string python = "python3";  // --python: the interpreter of the Dr.Jit peer
  std::string python_api;  // --python-api: the Python API row's interpreter; empty: `python`
  int repetitions = 5;
  int warmup = 1;
  bool json = false;
  bool csv = false;
  bool peers = true;
  bool help = false;
  // --specialisation: the scene families' specialised and generic kernels with their build
  // and cache-load times (specialisation.cpp) instead of the modes against the peers. The
  // families fix their own scenes; the sample count defaults to kSpecialisationSamples and the
  // modes to precise.
  bool specialisation = false;
  // --cold-builder: the study leaves the background builder to start at the first build that
  // needs it, as a process that never calls Context::start_background_builder does; by default
  // the study starts it with its Context, as an interactive application does at start-up.
  bool cold_builder = false;
  // --cull-threshold T: every clshade measurement shades with ShadeOptions::cull_threshold = T
  // and, in the same rounds, unculled, so each row carries both (the peers cannot cull).
  std::optional<double> cull_threshold;
  // --cull-tile-size: ShadeOptions::cull_tile_size of every culled measurement (0: the
  // library's choice).
  unsigned cull_tile_size = 0;
  // --culling: the light-culling study (culling.cpp) instead of the modes against the peers:
  // the many-light target on the demo G-buffer and the table of thresholds against light
  // counts. It fixes its own scenes and thresholds; the modes default to precise.
  bool culling = false;
  int image_width = 1000, image_height = 1000;  // --image: the target's G-buffer
  int table_width = 512, table_height = 512;    // --table-image: the table's
  unsigned target_lights = 4096;                // --target-lights
  std::vector<unsigned> light_counts = {64, 256, 1024, 4096, 16384};  // --light-counts
};

inline constexpr std::size_t kSpecialisationSamples = 1048576;
// The study's lights per sample that the target's ranges are chosen for.
inline constexpr double kCullingTargetReach = 64.0;

Options parse_options(const std::vector<std::string>& args);
std::string usage_text();

}  // namespace clshade::bench
