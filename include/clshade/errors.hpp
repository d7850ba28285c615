// Exceptions thrown by clshade. The library never exits the process.
#pragma once

#include <stdexcept>
#include <string>

namespace clshade {

// Base of everything clshade throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad user input: a scene file, sample arrays, a G-buffer or an option. The message names the
// file, the JSON path or the sample index and the offending value. Tools exit with code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

// No usable OpenCL platform or device, or a requested device or feature that is missing.
class DeviceError : public Error {
 public:
  using Error::Error;
};

// A failing OpenCL call: the call, the error's name and, for program builds, the options and the
// build log.
class OpenCLError : public Error {
 public:
  OpenCLError(std::string call, int code, std::string build_log = {}, std::string options = {});
  const std::string& call() const { return call_; }
  int code() const { return code_; }
  const std::string& build_log() const { return build_log_; }
  const std::string& build_options() const { return options_; }

 private:
  std::string call_;
  int code_;
  std::string build_log_;
  std::string options_;
};

// "CL_OUT_OF_RESOURCES" for -5, and so on; "CL_UNKNOWN_ERROR(<code>)" for codes it does not know.
std::string opencl_error_name(int code);

}  // namespace clshade
