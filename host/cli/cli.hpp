// The clshade tool's subcommands and their shared argument handling and reporting.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clshade/image_io.hpp"
#include "clshade/shader.hpp"

namespace clshade::cli {

// Bad command-line usage: exit code 2, with the subcommand's usage text.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --name value options and --flag switches of one subcommand.
class Args {
 public:
  // `valued` lists the options that take a value, `flags` the switches; anything else is a
  // UsageError. "--help" sets help().
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& valued,
       const std::vector<std::string>& flags);
  bool help() const { return help_; }
  bool has(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback = "") const;
  // Throws UsageError when missing.
  std::string require(const std::string& name) const;
  int get_int(const std::string& name, int fallback, int min, int max) const;

 private:
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

// Options common to the shading subcommands: --precision, --shape, --nonfinite and
// --cull-threshold (a finite number >= 0). The caller sets image_width, which the G-buffer gives.
ShadeOptions shade_options(const Args& args);

// Throws InputError unless `path` ends in .png or .exr.
void check_image_extension(const std::string& path);
// Throws InputError, naming `flag`, unless `path` ends in .png.
void check_png_extension(const std::string& flag, const std::string& path);

// UsageError for --aovs with an output that cannot hold the AOV layers (anything but EXR).
void check_aovs_output(const Args& args, const std::string& out_path);
// UsageError when two of the (option, path) pairs name one file: an output written over an
// input, or two outputs over each other. Paths are compared resolved (links, "..").
void check_distinct_files(const std::vector<std::pair<std::string, std::string>>& paths);

// Whether an image written to `out_path` carries the `lights` channel: EXR, with --aovs or
// --cull-threshold.
bool wants_lights_channel(const Args& args, const std::string& out_path);

// The output arrays of one shading run and the image layers they are written as.
class ShadeOutputs {
 public:
  // `aovs`: also the ambient, diffuse and specular terms; `lights`: the light count per sample.
  ShadeOutputs(std::size_t samples, bool aovs, bool lights);
  Outputs outputs() { return buffer_.view(); }
  const std::vector<std::uint32_t>& lights() const { return buffer_.lights; }
  // R, G, B; then ambient, diffuse and specular if asked for; then `lights` (one float channel)
  // if `lights_channel` and the counts were asked for.
  std::vector<ImageLayer> layers(bool lights_channel);

 private:
  OutputBuffer buffer_;
  std::vector<float> lights_float_;
};

// The kernel time of a run. The tool's contexts profile their queues, so it is always there; NaN
// (printed as such) if a device ever could not.
double kernel_seconds(const ShadeStats& stats);

// Samples a run shades (mask != 0).
std::size_t shaded_samples(const Samples& samples);

// With culling on: tiles, lights evaluated per sample, the bound, the culling time, and the
// throughput both as evaluated and counting every light. Nothing without culling.
void print_cull_stats(std::ostream& out, const ShadeOptions& options, const ShadeStats& stats,
                      std::size_t samples, std::size_t shaded);

int run_render(const std::vector<std::string>& args);
int run_shade(const std::vector<std::string>& args);
int run_devices(const std::vector<std::string>& args);
int run_warm(const std::vector<std::string>& args);

}  // namespace clshade::cli
