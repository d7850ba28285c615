// Building the shading program for a device, once per options string.
#pragma once

#include <string>

#include "context_impl.hpp"

namespace clshade {

// The OpenCL C source of `entry` (a file under kernels/), with every #include "name" of an
// embedded kernel file replaced by that file's text, so the device compiler needs no files.
std::string kernel_source(const std::string& entry);

// The program built from kernel_source(entry) with `options`, built on first use and kept in the
// context. Build failures throw OpenCLError carrying the build log and the options.
cl::Program& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                         double* build_seconds = nullptr);

}  // namespace clshade
