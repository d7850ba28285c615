// clshade-bench's command line.
#pragma once

#include <cstddef>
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
};

inline constexpr std::size_t kSpecialisationSamples = 1048576;

Options parse_options(const std::vector<std::string>& args);
std::string usage_text();

}  // namespace clshade::bench
