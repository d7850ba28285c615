// Building the shading program for a device, once per options string.
#pragma once

#include <string>

#include "context_impl.hpp"

namespace clshade {

// The OpenCL C source of `entry` (a file under kernels/), with every #include "name" of an
// embedded kernel file replaced by that file's text, so the device compiler needs no files.
std::string kernel_source(const std::string& entry);

// Where get_program found its program.
enum class ProgramOrigin { Memory, Disk, Built };

// The program built from kernel_source(entry) with `options`: from the context's memory, else
// from the on-disk cache (disk_cache.hpp), else built. Build failures throw OpenCLError carrying
// the build log and the options. A program built from source is stored on disk by
// store_program, once its kernels have been launched.
ProgramEntry& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                          double* seconds = nullptr, ProgramOrigin* origin = nullptr);

// Writes the entry's binary to the on-disk cache if it was built here and the cache is on;
// true when it was written. A failure warns once and never throws: a cache that cannot be
// written costs time, not correctness.
bool store_program(Context::Impl& ctx, ProgramEntry& entry);

}  // namespace clshade
