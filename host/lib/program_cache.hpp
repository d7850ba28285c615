// Building the shading program for a device, once per options string.
#pragma once

#include <string>

#include "context_impl.hpp"

namespace clshade {

// The OpenCL C source of `entry` (a file under kernels/), with every #include "name" of an
// embedded kernel file replaced by that file's text, so the device compiler needs no files.
std::string kernel_source(const std::string& entry);

// The program built from kernel_source(entry) with `options`: from the context's memory, else
// from the on-disk cache (disk_cache.hpp), else built and stored in both. Build failures throw
// OpenCLError carrying the build log and the options.
cl::Program& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                         double* build_seconds = nullptr);

}  // namespace clshade
