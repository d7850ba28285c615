// Helpers shared by the tests: seeded random scenes and samples, and comparisons that print the
// sample index and both values on failure.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "clshade/clshade.hpp"

namespace clshade::test {

// The process's OpenCL context on the default device, opened at the first call and closed by
// a GoogleTest environment before the process exits. Tests share it, as an application would,
// instead of paying OpenCL's start-up and the program loads once per test.
Context& context();

struct SceneRecipe {
  int directional = 1;
  int point = 2;
  int spot = 2;
  SpecularModel model = SpecularModel::Phong;
  bool clamp = false;
  int materials = 1;
  float max_shininess = 64.0f;  // shininess drawn from [1, max]
  float max_spot_exponent = 16.0f;
};

// A random scene whose lights sit in a box around the unit cube where samples lie.
Scene random_scene(std::mt19937& rng, const SceneRecipe& recipe);

// `n` random samples in [-1, 1]^3 with normals of random length in [0.5, 2] (not unit: the
// library normalises them), material indices uniform over `materials` (none when 0).
SampleBuffer random_samples(std::mt19937& rng, std::size_t n, int materials);

// A bound on each output channel's magnitude: every light term at its maximum (n.L = 1,
// S = 1, spot = 1) with the real attenuation. Error bounds of float kernels scale with it,
// because cancellation and rounding errors are relative to the terms, not to their sum.
std::vector<double> term_magnitude(const Scene& scene, const SampleBuffer& samples);

// Distance, in cosine units, of sample i from the nearest discontinuity of the model for any
// light: n.L = 0 (where Phong's specular jumps to 0) and a spot cone's boundary. Float and
// double evaluations may fall on different sides when it is below ~1e-5.
double discontinuity_margin(const Scene& scene, const SampleBuffer& samples, std::size_t i);

// The largest shininess or exponent of a spot with a cone: the p of the precision modes' bounds
// (docs/NUMERICS.md).
double largest_exponent(const Scene& scene);

// A unique empty directory under the system temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  // Names of the files now in the directory.
  std::vector<std::string> entries() const;

 private:
  std::string path_;
};

// Sets an environment variable (unsets it for nullptr) for one scope and puts the old value back.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  bool had_ = false;
  std::string old_;
};

// Runs a shell command, returning its exit status; stdout and stderr go to `output`.
int run_command(const std::string& command, std::string* output = nullptr);

// The clshade tool run with `args` (and `env` assignments before it): exit code and output.
struct CliRun {
  int code;
  std::string output;
};
CliRun run_cli(const std::string& args, const std::string& env = "");

// An image read back with OpenImageIO as float: every channel, interleaved, pixel by pixel.
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> names;
  std::vector<float> pixels;
  // The index of the channel called `name`, or -1.
  int channel(const std::string& name) const;
  float at(std::size_t pixel, int c) const { return pixels[pixel * channels + c]; }
  float at(int x, int y, int c) const { return at(static_cast<std::size_t>(y) * width + x, c); }
};

// Reads `path`; a failure to read is a test failure and gives an empty image.
Image read_image(const std::string& path);

}  // namespace clshade::test
