// The on-disk program cache: where it is and what it has done in this process. Programs are
// compiled once per (device, driver, kernel source, build options) and kept between processes;
// Shader::prepare fills the cache ahead of time. docs/API.md says more.
#pragma once

#include <cstdint>
#include <string>

namespace clshade {

struct ProgramCacheLocation {
  // The directory: $CLSHADE_CACHE_DIR if set and not empty, else $XDG_CACHE_HOME/clshade
  // (absolute paths only), else $HOME/.cache/clshade. Empty when the cache is off
  // (CLSHADE_CACHE_DIR=off, or no usable variable).
  std::string directory;
  // Which setting chose it (or turned the cache off), for messages: "CLSHADE_CACHE_DIR",
  // "XDG_CACHE_HOME", "HOME", ...
  std::string origin;
  bool enabled() const { return !directory.empty(); }
};

// Read from the environment now (the library reads it again at every cache lookup).
ProgramCacheLocation program_cache_location();

// Process-wide counts of what the library did to get programs ready, all Contexts together.
struct ProgramCacheCounters {
  std::uint64_t memory_hits = 0;     // found in a Context already
  std::uint64_t disk_loads = 0;      // created from a cached binary
  std::uint64_t builds = 0;          // compiled from source
  std::uint64_t stores = 0;          // entries written to the directory
  std::uint64_t store_failures = 0;  // entries that could not be written (warned once)
  std::uint64_t rejected = 0;        // entries found invalid, or binaries the driver refused
  // Background builds (Specialise::WhenReady) done by the helper process for this process: the
  // programs it compiled from source, and those it found in the cache already, stored by
  // another process meanwhile (helpers for the same program build it once, one at a time).
  std::uint64_t helper_builds = 0;
  std::uint64_t helper_loads = 0;
  // Helper processes started: one serves this process's background builds in turn, and stays
  // for the next feature set until it has been idle a minute (each start costs the driver's
  // start-up, about half a second of compile on PoCL).
  std::uint64_t helper_starts = 0;
  double build_seconds = 0, load_seconds = 0, store_seconds = 0;
};
ProgramCacheCounters program_cache_counters();

}  // namespace clshade
