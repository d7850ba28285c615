// Loads the Halide peer's module (peers/halide_peer.cpp) into a symbol scope of its own. Linked
// into clshade-bench directly, libHalide would put LLVM 14 into the global scope, where PoCL's
// LLVM 15 binds to parts of it and crashes compiling the first kernel; with RTLD_LOCAL neither
// library sees the other's LLVM.
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "peers.hpp"

namespace clshade::bench {
namespace {

using MakeFn = HalidePeer* (*)(const HostScene*, std::size_t, int, std::string*);

std::string executable_dir() {
  std::vector<char> buf(PATH_MAX + 1);
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return ".";
  std::string path(buf.data(), static_cast<std::size_t>(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

MakeFn load() {
  static std::once_flag once;
  static MakeFn make = nullptr;
  static std::string error;
  std::call_once(once, [] {
    // Beside the executable in the build tree, or where `cmake --install` puts it.
    const std::string dir = executable_dir();
    const std::string candidates[] = {dir + "/" CLSHADE_BENCH_HALIDE_MODULE,
                                      dir + "/" CLSHADE_BENCH_HALIDE_MODULE_FROM_BIN};
    for (const std::string& path : candidates) {
      if (access(path.c_str(), R_OK) != 0) continue;
      // No RTLD_DEEPBIND: RTLD_LOCAL already keeps each LLVM out of the other's lookups, and
      // with it libHalide would bind to libstdc++'s own std::cerr instead of the executable's
      // initialised copy and crash on its first message (AddressSanitizer refuses it too).
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        error = std::string("cannot load ") + path + ": " + dlerror();
        return;
      }
      // Never closed: Halide's JIT state lives until the process ends.
      make = reinterpret_cast<MakeFn>(dlsym(handle, "clshade_bench_make_halide_peer"));
      if (!make) error = path + " has no clshade_bench_make_halide_peer";
      return;
    }
    error = "the Halide peer's module " CLSHADE_BENCH_HALIDE_MODULE " is not beside " + dir +
            "/clshade-bench";
  });
  if (!make) throw std::runtime_error(error);
  return make;
}

}  // namespace

std::unique_ptr<HalidePeer> make_halide_peer(const HostScene& scene, std::size_t samples,
                                             HalidePeer::Power power) {
  const MakeFn make = load();
  std::string error;
  HalidePeer* peer = make(&scene, samples, static_cast<int>(power), &error);
  if (!peer) throw std::runtime_error("Halide: " + error);
  return std::unique_ptr<HalidePeer>(peer);
}

int halide_threads() {
  if (const char* env = std::getenv("HL_NUM_THREADS"); env && std::atoi(env) > 0)
    return std::atoi(env);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace clshade::bench
