#include "program_cache.hpp"

#include <chrono>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade_kernels.hpp"
#include "disk_cache.hpp"
#include "pocl_bundle.hpp"

namespace clshade {

namespace {

const char* find_embedded(const std::string& name) {
  for (const auto& f : embedded::clshade_kernels)
    if (name == f.name) return f.text;
  return nullptr;
}

void append_inlined(const std::string& name, std::string& out, std::set<std::string>& stack) {
  const char* text = find_embedded(name);
  if (!text) throw Error("kernel file '" + name + "' is not embedded in the library");
  if (!stack.insert(name).second) throw Error("kernel file '" + name + "' includes itself");
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  out += "#line 1 \"" + name + "\"\n";
  while (std::getline(in, line)) {
    ++line_no;
    const char* p = line.c_str();
    while (*p == ' ' || *p == '\t') ++p;
    if (std::strncmp(p, "#include \"", 10) == 0) {
      const char* begin = p + 10;
      const char* end = std::strchr(begin, '"');
      if (end) {
        append_inlined(std::string(begin, end), out, stack);
        // Keep compiler messages pointing at the right line of the including file.
        out += "#line " + std::to_string(line_no + 1) + " \"" + name + "\"\n";
        continue;
      }
    }
    out += line;
    out += '\n';
  }
  stack.erase(name);
}

}  // namespace

std::string kernel_source(const std::string& entry) {
  std::string out;
  std::set<std::string> stack;
  append_inlined(entry, out, stack);
  return out;
}

namespace {

struct EntrySource {
  std::string text;
  std::uint64_t hash;
};

// The embedded sources never change while the process runs: assemble and hash each once, so
// an in-memory hit costs a map lookup.
const EntrySource& entry_source(const std::string& entry) {
  static std::mutex mutex;
  static std::map<std::string, EntrySource> sources;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = sources.find(entry);
  if (it == sources.end()) {
    std::string text = kernel_source(entry);
    const std::uint64_t hash = disk_cache::fnv1a64(text);
    it = sources.emplace(entry, EntrySource{std::move(text), hash}).first;
  }
  return it->second;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A program from a cached binary, or nullopt when the driver refuses it (a driver update that
// kept its version string, say).
std::optional<cl::Program> program_from_binary(Context::Impl& ctx, const std::string& options,
                                               const std::vector<unsigned char>& binary,
                                               std::string* why) {
  // PoCL aborts on some damaged bundles instead of refusing them (pocl_bundle.hpp).
  if (pocl_bundle::check(binary.data(), binary.size(), why) == pocl_bundle::Verdict::Broken)
    return std::nullopt;
  try {
    std::vector<cl_int> status;
    cl::Program program(ctx.context, std::vector<cl::Device>{ctx.device},
                        cl::Program::Binaries{binary}, &status);
    program.build(std::vector<cl::Device>{ctx.device}, options.c_str());
    return program;
  } catch (const cl::Error& e) {
    *why = std::string("the driver refused the cached binary: ") + e.what() + " (" +
           opencl_error_name(e.err()) + ")";
    return std::nullopt;
  }
}

// The program's binary for the context's device; false with `error` when the driver has none.
bool read_binary(Context::Impl& ctx, cl::Program& program, std::vector<unsigned char>& binary,
                 std::string& error) {
  try {
    std::vector<std::size_t> sizes = program.getInfo<CL_PROGRAM_BINARY_SIZES>();
    cl::Program::Binaries binaries = program.getInfo<CL_PROGRAM_BINARIES>();
    if (sizes.size() != 1 || binaries.size() != 1 || binaries[0].size() != sizes[0] ||
        sizes[0] == 0) {
      error = "the driver returned no program binary for " + ctx.info.device_name;
      return false;
    }
    binary = std::move(binaries[0]);
    return true;
  } catch (const cl::Error& e) {
    error = std::string("cannot read the program binary: ") + e.what() + " (" +
            opencl_error_name(e.err()) + ")";
    return false;
  }
}

void store_failed(const std::string& error) {
  disk_cache::count(disk_cache::Event::StoreFailure);
  disk_cache::warn_once("program cache: " + error +
                        "; programs are rebuilt in each process (CLSHADE_CACHE_DIR picks another "
                        "directory, CLSHADE_CACHE_DIR=off turns the cache off)");
}

// Reading CL_PROGRAM_BINARIES makes PoCL compile generic work-group functions for every
// kernel, about as long as the build itself: only done once a cache file is open for writing.
bool store_binary(Context::Impl& ctx, cl::Program& program, const std::string& dir,
                  const std::string& key) {
  const auto t0 = std::chrono::steady_clock::now();
  disk_cache::PendingEntry entry(dir, key);
  std::string error = entry.error();
  std::vector<unsigned char> binary;
  if (entry.ok() && read_binary(ctx, program, binary, error)) {
    std::string why;
    if (pocl_bundle::check(binary.data(), binary.size(), &why) == pocl_bundle::Verdict::Broken) {
      // A one-off (pocl_bundle.hpp): the program works in this process, and the next one that
      // needs it builds and stores it again.
      disk_cache::count(disk_cache::Event::StoreFailure);
      disk_cache::warn_once("program cache: not stored, " + why +
                            " (was PoCL's cache directory cleared during the build?)");
      return false;
    }
    if (entry.commit(binary)) {
      disk_cache::count(disk_cache::Event::Store, seconds_since(t0));
      return true;
    }
    error = entry.error();
  }
  store_failed(error);
  return false;
}

bool has_nonce(const std::string& options) {
  return options.find("-DCLSHADE_BUILD_NONCE") != std::string::npos;
}

}  // namespace

std::optional<cl::Program> load_program(Context::Impl& ctx, const std::string& entry,
                                        const std::string& options, double* seconds) {
  if (seconds) *seconds = 0.0;
  // A build nonce asks for a real compile, and its one-off key would only litter the directory.
  const std::string dir = has_nonce(options) ? std::string() : disk_cache::directory();
  if (dir.empty()) return std::nullopt;
  const std::string key = program_key(ctx, entry, options);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<unsigned char> binary;
  std::string why;
  const disk_cache::LoadStatus status = disk_cache::load(dir, key, binary, &why);
  if (status == disk_cache::LoadStatus::Missing) return std::nullopt;
  std::optional<cl::Program> loaded;
  if (status == disk_cache::LoadStatus::Loaded)
    loaded = program_from_binary(ctx, options, binary, &why);
  if (!loaded) {
    // An invalid entry is rebuilt by get_program and overwritten.
    disk_cache::count(disk_cache::Event::Rejected);
    return std::nullopt;
  }
  const double t = seconds_since(t0);
  disk_cache::count(disk_cache::Event::DiskLoad, t);
  if (seconds) *seconds = t;
  return loaded;
}

ProgramEntry* find_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                           double* seconds, ProgramOrigin* origin) {
  std::string key = program_key(ctx, entry, options);
  if (seconds) *seconds = 0.0;
  auto it = ctx.programs.find(key);
  if (it != ctx.programs.end()) {
    disk_cache::count(disk_cache::Event::MemoryHit);
    if (origin) *origin = ProgramOrigin::Memory;
    return &it->second;
  }
  std::optional<cl::Program> loaded = load_program(ctx, entry, options, seconds);
  if (!loaded) return nullptr;
  if (origin) *origin = ProgramOrigin::Disk;
  ProgramEntry made;
  made.key = key;
  made.kernel_name = entry.substr(0, entry.rfind('.'));
  made.program = std::move(*loaded);
  return &ctx.programs.emplace(std::move(key), std::move(made)).first->second;
}

cl::Program build_program(const cl::Context& context, const cl::Device& device,
                          const std::string& entry, const std::string& options) {
  const EntrySource& source = entry_source(entry);
  cl::Program program = cl_call([&] { return cl::Program(context, source.text); });
  try {
    program.build(std::vector<cl::Device>{device}, options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
    } catch (const cl::Error&) {
    }
    throw OpenCLError("clBuildProgram(" + entry + ")", e.err(), log, options);
  }
  return program;
}

std::string program_key(const Context::Impl& ctx, const std::string& entry,
                        const std::string& options) {
  return disk_cache::key_text(ctx.info, entry, entry_source(entry).hash, options);
}

ProgramEntry& add_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                          cl::Program program, bool built_here) {
  ProgramEntry made;
  made.key = program_key(ctx, entry, options);
  made.kernel_name = entry.substr(0, entry.rfind('.'));
  made.program = std::move(program);
  made.built_here = built_here && !has_nonce(options) && !disk_cache::directory().empty();
  const std::string key = made.key;
  return ctx.programs.insert_or_assign(key, std::move(made)).first->second;
}

ProgramEntry& get_program(Context::Impl& ctx, const std::string& entry, const std::string& options,
                          double* seconds, ProgramOrigin* origin) {
  if (ProgramEntry* found = find_program(ctx, entry, options, seconds, origin)) return *found;
  const auto t0 = std::chrono::steady_clock::now();
  cl::Program program = build_program(ctx.context, ctx.device, entry, options);
  const double t = seconds_since(t0);
  disk_cache::count(disk_cache::Event::Build, t);
  if (seconds) *seconds = t;
  if (origin) *origin = ProgramOrigin::Built;
  return add_program(ctx, entry, options, std::move(program), true);
}

bool store_program(Context::Impl& ctx, ProgramEntry& entry) {
  if (!entry.built_here) return false;
  entry.built_here = false;  // one try per program: a failure has warned already
  const std::string dir = disk_cache::directory();
  if (dir.empty()) return false;
  return store_binary(ctx, entry.program, dir, entry.key);
}

}  // namespace clshade
