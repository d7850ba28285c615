// The clshade tool's subcommands and their shared argument handling.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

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

// Options common to the shading subcommands: --device, --precision, --shape.
ShadeOptions shade_options(const Args& args);

// Throws InputError unless `path` ends in .png or .exr.
void check_image_extension(const std::string& path);

int run_render(const std::vector<std::string>& args);
int run_shade(const std::vector<std::string>& args);
int run_devices(const std::vector<std::string>& args);
int run_warm(const std::vector<std::string>& args);

}  // namespace clshade::cli
