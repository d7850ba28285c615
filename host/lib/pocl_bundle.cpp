// The layout walked here is that of PoCL 3.1's lib/CL/pocl_binary.c (format version 9), all
// integers little-endian:
//   "poclbin\0", device id (u64), version (u32), kernel count (u32), flags (u64),
//   root entry count (u32), the program's build hash (41 bytes);
//   per root entry: its size (u64), then files, each a name and a content, each a u32 length
//   and its bytes;
//   per kernel: a record whose first u64 is the record's whole size.
// PoCL asserts that a root entry, a file name and the kernel count are not empty.
#include "pocl_bundle.hpp"

#include <cstdint>
#include <cstring>

namespace clshade::pocl_bundle {

namespace {

constexpr std::uint32_t kKnownVersion = 9;
constexpr std::size_t kHashBytes = 41;
constexpr std::size_t kHeaderBytes = 8 + 8 + 4 + 4 + 8 + 4 + kHashBytes;

std::uint64_t read_le(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// A cursor over [at, end) that never reads past end.
struct Reader {
  const unsigned char* data;
  std::size_t at, end;
  bool take(int bytes, std::uint64_t& v) {
    if (end - at < static_cast<std::size_t>(bytes)) return false;
    v = read_le(data + at, bytes);
    at += static_cast<std::size_t>(bytes);
    return true;
  }
  bool skip(std::uint64_t bytes) {
    if (end - at < bytes) return false;
    at += static_cast<std::size_t>(bytes);
    return true;
  }
};

Verdict broken(std::string* why, const std::string& what) {
  if (why) *why = "PoCL program binary " + what;
  return Verdict::Broken;
}

}  // namespace

Verdict check(const unsigned char* data, std::size_t size, std::string* why) {
  if (size < kHeaderBytes || std::memcmp(data, "poclbin", 8) != 0) return Verdict::Other;
  if (read_le(data + 16, 4) != kKnownVersion) return Verdict::Other;
  const std::uint64_t kernels = read_le(data + 20, 4);
  const std::uint64_t roots = read_le(data + 32, 4);
  if (roots == 0) return broken(why, "has no program entry");
  if (kernels == 0) return broken(why, "has no kernel");
  Reader r{data, kHeaderBytes, size};
  for (std::uint64_t i = 0; i < roots; ++i) {
    std::uint64_t bytes = 0;
    if (!r.take(8, bytes)) return broken(why, "ends inside its program entries");
    if (bytes == 0)
      return broken(why, "has an empty program entry (program.bc was gone when it was read)");
    if (r.end - r.at < bytes) return broken(why, "has a program entry longer than the binary");
    Reader files{data, r.at, r.at + static_cast<std::size_t>(bytes)};
    while (files.at < files.end) {
      std::uint64_t name = 0, content = 0;
      if (!files.take(4, name) || name == 0 || !files.skip(name) || !files.take(4, content) ||
          !files.skip(content))
        return broken(why, "has a malformed file in its program entry");
    }
    r.at = files.end;
  }
  for (std::uint64_t k = 0; k < kernels; ++k) {
    std::uint64_t record = 0;  // the record's size, these 8 bytes included
    if (!r.take(8, record)) return broken(why, "ends before its kernel records");
    if (record < 8 || !r.skip(record - 8)) return broken(why, "has a kernel record out of bounds");
  }
  if (r.at != size) return broken(why, "has bytes after its last kernel record");
  return Verdict::Whole;
}

}  // namespace clshade::pocl_bundle
