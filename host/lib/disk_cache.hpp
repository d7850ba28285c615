// Program binaries kept on disk between processes, so that a process pays a driver compile only
// the first time a (device, driver, kernel source, options) combination is ever used.
//
// Where: $CLSHADE_CACHE_DIR if set and not empty, else $XDG_CACHE_HOME/clshade (absolute paths
// only, as the XDG spec asks), else $HOME/.cache/clshade. CLSHADE_CACHE_DIR=off turns the disk
// cache off. The variables are read at every lookup that misses the in-memory cache.
//
// One file per key, named by the FNV-1a hash of the key text. A file is trusted only when its
// magic, format version, full key text, length and checksum all match; anything else is
// ignored and replaced. Files are written to a temporary name in the same directory and
// renamed, so readers never see a partial file and any number of processes can share it.
//
// This header needs no OpenCL headers: the CLI reads the counters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clshade/context.hpp"
#include "clshade/program_cache.hpp"

namespace clshade::disk_cache {

inline constexpr std::uint32_t kFormatVersion = 1;

// 64-bit FNV-1a: stable across builds and machines, unlike std::hash.
std::uint64_t fnv1a64(const void* data, std::size_t size);
inline std::uint64_t fnv1a64(const std::string& s) { return fnv1a64(s.data(), s.size()); }
std::string hex64(std::uint64_t v);

// Everything a program binary depends on, as text: platform, device, device version, driver
// version, kernel entry file, source hash and build options. Also the in-memory key.
std::string key_text(const DeviceInfo& device, const std::string& entry, std::uint64_t source_hash,
                     const std::string& options);

// The cache directory from the environment; empty when the disk cache is off. `origin` (when
// given) says which setting chose it, for messages.
std::string directory(std::string* origin = nullptr);

// The file holding `key` in `dir`.
std::string entry_path(const std::string& dir, const std::string& key);

// The bytes of an entry file: header (magic, format version, key length, binary length,
// binary checksum), the key text, then the binary.
std::vector<unsigned char> encode(const std::string& key, const std::vector<unsigned char>& binary);

// The binary in `file` if it is a whole, uncorrupted entry for exactly `key`; otherwise nullopt
// and `why` says what was wrong.
std::optional<std::vector<unsigned char>> decode(const std::vector<unsigned char>& file,
                                                 const std::string& key, std::string* why);

enum class LoadStatus { Missing, Loaded, Invalid };

// Reads the entry for `key` from `dir`. Invalid entries (with `why`) are left for the caller
// to overwrite; they are never returned.
LoadStatus load(const std::string& dir, const std::string& key, std::vector<unsigned char>& binary,
                std::string* why);

// A store in two steps: open a temporary file first, so that a directory that cannot be written
// is found before the caller pays for fetching the binary (a compile of its own on PoCL).
class PendingEntry {
 public:
  PendingEntry(const std::string& dir, const std::string& key);
  ~PendingEntry();
  PendingEntry(const PendingEntry&) = delete;
  PendingEntry& operator=(const PendingEntry&) = delete;

  bool ok() const { return fd_ >= 0; }
  const std::string& error() const { return error_; }
  // Writes the entry and renames it into place; false (see error()) when that fails.
  bool commit(const std::vector<unsigned char>& binary);

 private:
  std::string dir_, key_, final_path_, temp_path_, error_;
  int fd_ = -1;
};

// Both steps at once; false with `why` on failure.
bool store(const std::string& dir, const std::string& key, const std::vector<unsigned char>& binary,
           std::string* why);

// Prints `message` to stderr as "clshade: warning: ...", only the first time in the process: a
// cache that cannot be written costs time, never correctness, so one line is enough.
void warn_once(const std::string& message);

// What get_program did, process-wide (the public program_cache_counters()).
using Counters = ProgramCacheCounters;
Counters counters();

// For program_cache.cpp.
enum class Event {
  MemoryHit,
  DiskLoad,
  Build,
  Store,
  StoreFailure,
  Rejected,
  HelperBuild,
  HelperLoad,
  HelperStart
};
void count(Event event, double seconds = 0.0);

}  // namespace clshade::disk_cache
