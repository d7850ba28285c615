// Building the shading program for a device, once per options string.
#pragma once

#include <optional>
#include <string>

#include "context_impl.hpp"

namespace clshade {

// The OpenCL C source of `entry` (a file under kernels/), with every #include "name" of an
// embedded kernel file replaced by that file's text, so the device compiler needs no files.
std::string kernel_source(const std::string& entry);

// Where get_program found its program.
enum class ProgramOrigin { Memory, Disk, Built };

// The program built from kernel_source(entry) with `options`, from the context's memory or the
// on-disk cache (disk_cache.hpp); null when neither holds it. `seconds`: what the lookup cost.
ProgramEntry* find_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                           double* seconds = nullptr, ProgramOrigin* origin = nullptr);

// The program from the on-disk cache alone, leaving the context's table as it is, so that any
// thread may call it; nullopt when the cache does not hold it.
std::optional<cl::Program> load_program(Context::Impl& ctx, const std::string& entry,
                                        const std::string& options, double* seconds = nullptr);

// find_program, else a build from source. Build failures throw OpenCLError carrying the build
// log and the options. A program built from source is stored on disk by store_program, once
// its kernel has been launched.
ProgramEntry& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                          double* seconds = nullptr, ProgramOrigin* origin = nullptr);

// A build from source, touching no cache: clBuildProgram may run on any thread.
cl::Program build_program(const cl::Context& context, const cl::Device& device,
                          const std::string& entry, const std::string& options);

// The key the caches know a program by.
std::string program_key(const Context::Impl& ctx, const std::string& entry,
                        const std::string& options);

// Puts a program built elsewhere (a background build) in the context's table, replacing any.
ProgramEntry& add_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                          cl::Program program, bool built_here);

// Writes the entry's binary to the on-disk cache if it was built here and the cache is on;
// true when it was written. A failure warns once and never throws: a cache that cannot be
// written costs time, not correctness.
bool store_program(Context::Impl& ctx, ProgramEntry& entry);

}  // namespace clshade
