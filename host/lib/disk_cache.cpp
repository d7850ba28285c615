#include "disk_cache.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>

namespace clshade::disk_cache {

namespace {

constexpr unsigned char kMagic[8] = {'C', 'L', 'S', 'H', 'P', 'R', 'O', 'G'};
// magic, format version (u32), key length (u32), binary length (u64), binary FNV-1a (u64)
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8 + 8;
// Nothing the driver produces for these kernels comes near this; a larger file is not ours and
// is not worth reading.
constexpr std::uint64_t kMaxBinary = 256ull << 20;
constexpr std::uint32_t kMaxKey = 64u << 10;

// Little-endian whatever the host, so a cache directory means the same on every machine.
void put(unsigned char* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}

std::uint64_t get(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::string errno_text(int err) { return std::strerror(err); }

bool write_all(int fd, const unsigned char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// A writer killed between opening its temporary file and the rename leaves the file behind.
// A store takes seconds, so one an hour old has no live writer.
void remove_stale_temporaries(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto cutoff = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.find(".clprog.tmp-") == std::string::npos) continue;
    std::error_code time_ec;
    const auto written = fs::last_write_time(it->path(), time_ec);
    if (!time_ec && written < cutoff) fs::remove(it->path(), time_ec);
  }
}

struct AtomicCounters {
  std::atomic<std::uint64_t> n[9]{};
  std::atomic<std::uint64_t> ns[3]{};  // build, load, store
};

AtomicCounters& counters_storage() {
  static AtomicCounters c;
  return c;
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string key_text(const DeviceInfo& device, const std::string& entry, std::uint64_t source_hash,
                     const std::string& options) {
  // The format version is part of the key, so library versions with different file formats
  // use different files instead of overwriting each other's.
  std::ostringstream os;
  os << "clshade program cache " << kFormatVersion << "\n"
     << "platform: " << device.platform_name << "\n"
     << "device: " << device.device_name << "\n"
     << "device version: " << device.device_version << "\n"
     << "driver: " << device.driver_version << "\n"
     << "entry: " << entry << "\n"
     << "source fnv1a64: " << hex64(source_hash) << "\n"
     << "options: " << options << "\n";
  return os.str();
}

std::string directory(std::string* origin) {
  auto set = [](const char* name) -> const char* {
    const char* v = std::getenv(name);
    return v && *v ? v : nullptr;
  };
  auto say = [&](const std::string& s) {
    if (origin) *origin = s;
  };
  if (const char* dir = set("CLSHADE_CACHE_DIR")) {
    if (std::strcmp(dir, "off") == 0) {
      say("CLSHADE_CACHE_DIR=off");
      return "";
    }
    say("CLSHADE_CACHE_DIR");
    return dir;
  }
  if (const char* xdg = set("XDG_CACHE_HOME"); xdg && xdg[0] == '/') {
    say("XDG_CACHE_HOME");
    return std::string(xdg) + "/clshade";
  }
  if (const char* home = set("HOME")) {
    say("HOME");
    return std::string(home) + "/.cache/clshade";
  }
  say("no CLSHADE_CACHE_DIR, XDG_CACHE_HOME or HOME");
  return "";
}

std::string entry_path(const std::string& dir, const std::string& key) {
  return dir + "/" + hex64(fnv1a64(key)) + ".clprog";
}

std::vector<unsigned char> encode(const std::string& key,
                                  const std::vector<unsigned char>& binary) {
  std::vector<unsigned char> out(kHeaderSize + key.size() + binary.size());
  unsigned char* p = out.data();
  std::memcpy(p, kMagic, sizeof kMagic);
  put(p + 8, kFormatVersion, 4);
  put(p + 12, key.size(), 4);
  put(p + 16, binary.size(), 8);
  put(p + 24, fnv1a64(binary.data(), binary.size()), 8);
  if (!key.empty()) std::memcpy(p + kHeaderSize, key.data(), key.size());
  if (!binary.empty()) std::memcpy(p + kHeaderSize + key.size(), binary.data(), binary.size());
  return out;
}

std::optional<std::vector<unsigned char>> decode(const std::vector<unsigned char>& file,
                                                 const std::string& key, std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<std::vector<unsigned char>> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (file.size() < kHeaderSize) return fail("shorter than the header");
  const unsigned char* p = file.data();
  if (std::memcmp(p, kMagic, sizeof kMagic) != 0) return fail("not a clshade program cache file");
  const std::uint64_t version = get(p + 8, 4);
  if (version != kFormatVersion) {
    return fail("format version " + std::to_string(version) + ", expected " +
                std::to_string(kFormatVersion));
  }
  const std::uint64_t key_size = get(p + 12, 4);
  const std::uint64_t binary_size = get(p + 16, 8);
  const std::uint64_t checksum = get(p + 24, 8);
  if (key_size > kMaxKey || binary_size > kMaxBinary) return fail("implausible lengths");
  if (file.size() != kHeaderSize + key_size + binary_size) {
    return fail("size " + std::to_string(file.size()) + " does not match its header (" +
                std::to_string(kHeaderSize + key_size + binary_size) + ")");
  }
  // The full key, not just the hash in the file name: a collision or an entry for another
  // device or driver must not be loaded.
  const char* stored_key = reinterpret_cast<const char*>(p + kHeaderSize);
  if (key_size != key.size() || std::memcmp(stored_key, key.data(), key.size()) != 0) {
    return fail("written for another key");
  }
  const unsigned char* bin = p + kHeaderSize + key_size;
  if (fnv1a64(bin, binary_size) != checksum) return fail("checksum mismatch");
  if (binary_size == 0) return fail("empty binary");
  return std::vector<unsigned char>(bin, bin + binary_size);
}

LoadStatus load(const std::string& dir, const std::string& key, std::vector<unsigned char>& binary,
                std::string* why) {
  const std::string path = entry_path(dir, key);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT || errno == ENOTDIR) return LoadStatus::Missing;
    if (why) *why = "cannot open " + path + ": " + errno_text(errno);
    return LoadStatus::Invalid;
  }
  auto invalid = [&](const std::string& reason) {
    ::close(fd);
    if (why) *why = path + ": " + reason;
    return LoadStatus::Invalid;
  };
  struct stat st {};
  if (::fstat(fd, &st) != 0) return invalid(errno_text(errno));
  if (!S_ISREG(st.st_mode)) return invalid("not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > kHeaderSize + kMaxKey + kMaxBinary) {
    return invalid("too large to be an entry");
  }
  std::vector<unsigned char> file(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < file.size()) {
    const ssize_t r = ::read(fd, file.data() + got, file.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return invalid(errno_text(errno));
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  file.resize(got);
  std::string reason;
  auto decoded = decode(file, key, &reason);
  if (!decoded) {
    if (why) *why = path + ": " + reason;
    return LoadStatus::Invalid;
  }
  binary = std::move(*decoded);
  return LoadStatus::Loaded;
}

PendingEntry::PendingEntry(const std::string& dir, const std::string& key)
    : dir_(dir), key_(key), final_path_(entry_path(dir, key)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) {
    error_ = "cannot create " + dir_ + ": " + ec.message();
    return;
  }
  remove_stale_temporaries(dir_);
  // Unique per process, thread and attempt, so racing writers never share a temporary file.
  static std::atomic<unsigned> serial{0};
  std::random_device rd;
  std::ostringstream name;
  name << final_path_ << ".tmp-" << ::getpid() << '-' << std::hex
       << (std::hash<std::thread::id>{}(std::this_thread::get_id()) & 0xffffff) << '-'
       << serial.fetch_add(1) << '-' << rd();
  temp_path_ = name.str();
  fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) error_ = "cannot write in " + dir_ + ": " + errno_text(errno);
}

PendingEntry::~PendingEntry() {
  if (fd_ >= 0) ::close(fd_);
  if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
}

bool PendingEntry::commit(const std::vector<unsigned char>& binary) {
  if (fd_ < 0) return false;
  const std::vector<unsigned char> bytes = encode(key_, binary);
  // No fsync: after a crash the worst case is a short or empty file, which the next reader
  // rejects and rebuilds, and skipping it keeps the store off the disk's latency.
  const bool written = write_all(fd_, bytes.data(), bytes.size());
  const int write_errno = errno;
  const bool closed = ::close(fd_) == 0;
  fd_ = -1;
  if (!written || !closed) {
    error_ = "cannot write " + temp_path_ + ": " + errno_text(written ? errno : write_errno);
    return false;
  }
  if (std::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    error_ = "cannot rename into " + final_path_ + ": " + errno_text(errno);
    return false;
  }
  temp_path_.clear();
  return true;
}

bool store(const std::string& dir, const std::string& key, const std::vector<unsigned char>& binary,
           std::string* why) {
  PendingEntry entry(dir, key);
  if (entry.ok() && entry.commit(binary)) return true;
  if (why) *why = entry.error();
  return false;
}

void warn_once(const std::string& message) {
  static std::atomic<bool> warned{false};
  if (!warned.exchange(true)) std::cerr << "clshade: warning: " << message << "\n";
}

Counters counters() {
  const AtomicCounters& a = counters_storage();
  Counters c;
  c.memory_hits = a.n[static_cast<int>(Event::MemoryHit)];
  c.disk_loads = a.n[static_cast<int>(Event::DiskLoad)];
  c.builds = a.n[static_cast<int>(Event::Build)];
  c.stores = a.n[static_cast<int>(Event::Store)];
  c.store_failures = a.n[static_cast<int>(Event::StoreFailure)];
  c.rejected = a.n[static_cast<int>(Event::Rejected)];
  c.helper_builds = a.n[static_cast<int>(Event::HelperBuild)];
  c.helper_loads = a.n[static_cast<int>(Event::HelperLoad)];
  c.helper_starts = a.n[static_cast<int>(Event::HelperStart)];
  c.build_seconds = static_cast<double>(a.ns[0]) * 1e-9;
  c.load_seconds = static_cast<double>(a.ns[1]) * 1e-9;
  c.store_seconds = static_cast<double>(a.ns[2]) * 1e-9;
  return c;
}

void count(Event event, double seconds) {
  AtomicCounters& a = counters_storage();
  a.n[static_cast<int>(event)].fetch_add(1);
  const auto ns = static_cast<std::uint64_t>(seconds * 1e9);
  if (event == Event::Build) a.ns[0].fetch_add(ns);
  if (event == Event::DiskLoad) a.ns[1].fetch_add(ns);
  if (event == Event::Store) a.ns[2].fetch_add(ns);
}

}  // namespace clshade::disk_cache

namespace clshade {

ProgramCacheLocation program_cache_location() {
  ProgramCacheLocation l;
  l.directory = disk_cache::directory(&l.origin);
  return l;
}

ProgramCacheCounters program_cache_counters() { return disk_cache::counters(); }

}  // namespace clshade
