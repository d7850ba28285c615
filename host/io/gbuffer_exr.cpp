// G-buffers as OpenEXR files: world positions and normals, optional material indices and mask.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "atomic_write.hpp"
#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"

namespace clshade {
namespace {

constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 31;
// The header alone sizes every buffer, so a few damaged or hostile bytes could declare gigabytes.
// Past kAlwaysDecodedBytes, a file must hold at least 1 byte per kMaxCompressionRatio decoded
// bytes, which keeps memory proportional to the file. OpenEXR's lossless codecs stay under about
// 1032:1 (zlib's limit) on any data; only lossy DWA on a near-constant image does better, and
// G-buffers (positions, normals) are not constant.
constexpr std::uint64_t kAlwaysDecodedBytes = std::uint64_t{16} << 20;
constexpr std::uint64_t kMaxCompressionRatio = 1024;
// Planar float xyz positions and normals, a uint32 material and a uint8 mask per sample.
constexpr std::uint64_t kBytesPerSample = 6 * sizeof(float) + sizeof(std::uint32_t) + 1;

// Memory the kernel says it can give without swapping; 0 when unknown.
std::uint64_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page_size > 0) {
    return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
  }
  return 0;
}

std::string channel_list(const OIIO::ImageSpec& spec) {
  std::string list;
  for (const std::string& name : spec.channelnames) {
    if (!list.empty()) list += ", ";
    list += name;
  }
  return list.empty() ? "(none)" : list;
}

struct ChannelMap {
  int p[3] = {-1, -1, -1};
  int n[3] = {-1, -1, -1};
  int material = -1;
  int alpha = -1;
};

ChannelMap find_channels(const OIIO::ImageSpec& spec) {
  auto index = [&](const std::string& name) { return spec.channelindex(name); };
  ChannelMap map;
  const char* axes[3] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    map.p[a] = index(std::string("P.") + axes[a]);
    map.n[a] = index(std::string("N.") + axes[a]);
  }
  map.material = index("material");
  map.alpha = index("A");
  const bool complete = map.p[0] >= 0 && map.p[1] >= 0 && map.p[2] >= 0 && map.n[0] >= 0 &&
                        map.n[1] >= 0 && map.n[2] >= 0;
  if (complete) return map;

  // Blender multilayer: <layer>.Position.X and <layer>.Normal.X; the first complete layer wins.
  const std::string suffix = ".Position.X";
  for (const std::string& name : spec.channelnames) {
    if (name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string layer = name.substr(0, name.size() - suffix.size());
    ChannelMap blender;
    bool found = true;
    for (int a = 0; a < 3; ++a) {
      blender.p[a] = index(layer + ".Position." + axes[a]);
      blender.n[a] = index(layer + ".Normal." + axes[a]);
      found = found && blender.p[a] >= 0 && blender.n[a] >= 0;
    }
    if (!found) continue;
    blender.material = map.material;
    // Blender keeps coverage in the combined pass's alpha (transparent film: 0 is background).
    blender.alpha = map.alpha >= 0 ? map.alpha : index(layer + ".Combined.A");
    return blender;
  }
  return map;
}

void read_channel(OIIO::ImageInput& in, const std::string& path, int channel, OIIO::TypeDesc type,
                  void* data) {
  if (!in.read_image(0, 0, channel, channel + 1, type, data)) {
    std::string err = in.geterror();
    if (err.empty()) err = OIIO::geterror();
    throw InputError(path + ": cannot read channel '" + in.spec().channelnames[channel] +
                     "': " + err);
  }
}

std::string format_value(float v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return a * b;
}

std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) { return a / b + (a % b != 0 ? 1 : 0); }

// Scanlines per chunk for each OpenEXR compression code; unknown codes get the largest.
std::uint64_t lines_per_chunk(int compression) {
  switch (compression) {
    case 0:  // none
    case 1:  // RLE
    case 2:  // ZIPS
      return 1;
    case 3:  // ZIP
    case 5:  // PXR24
      return 16;
    case 4:  // PIZ
    case 6:  // B44
    case 7:  // B44A
    case 8:  // DWAA
      return 32;
    default:  // DWAB
      return 256;
  }
}

// What OpenEXR sizes its buffers from: one header of a (possibly multi-part) file.
struct ExrPart {
  bool has_window = false;
  std::int64_t width = 0;
  std::int64_t height = 0;
  std::uint64_t pixel_bytes = 0;  // all channels, ignoring subsampling (an overestimate)
  int channels = 0;
  int compression = 0;
  bool tiled = false;
  bool deep = false;
  std::uint64_t tile_width = 0;
  std::uint64_t tile_height = 0;
};

// Little-endian fields of an EXR header, every read checked against the end of the file.
class ExrHeaderReader {
 public:
  ExrHeaderReader(const std::string& path, std::uint64_t size)
      : path_(path), in_(path, std::ios::binary), size_(size) {
    if (!in_) fail(std::string("cannot open: ") + std::strerror(errno));
  }

  std::uint64_t remaining() const { return size_ - pos_; }

  void bytes(void* out, std::uint64_t n) {
    if (n > remaining() || !in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n))) {
      fail("the header is truncated");
    }
    pos_ += n;
  }
  std::uint8_t u8() {
    std::uint8_t b;
    bytes(&b, 1);
    return b;
  }
  std::uint32_t u32() {
    unsigned char b[4];
    bytes(b, 4);
    return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
           std::uint32_t{b[3]} << 24;
  }
  std::int32_t i32() {
    const std::uint32_t u = u32();
    std::int32_t v;
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  // A NUL-terminated name; OpenEXR's are at most 255 characters.
  std::string name() {
    std::string s;
    for (;;) {
      const char c = static_cast<char>(u8());
      if (c == '\0') return s;
      if (s.size() == 255) fail("the header holds a name longer than 255 characters");
      s += c;
    }
  }
  void skip(std::uint64_t n) {
    if (n > remaining()) fail("the header is truncated");
    in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
    pos_ += n;
  }
  bool at_nul() {
    if (remaining() == 0) fail("the header is truncated");
    if (in_.peek() != 0) return false;
    skip(1);
    return true;
  }

  [[noreturn]] void fail(const std::string& reason) const {
    throw InputError("cannot read G-buffer '" + path_ + "': " + reason);
  }

 private:
  const std::string& path_;
  std::ifstream in_;
  std::uint64_t size_;
  std::uint64_t pos_ = 0;
};

// The bytes OpenEXR's reader takes for each fixed-size attribute type, whatever the attribute's
// declared size says: a mismatch would put its reading and this one out of step.
std::uint64_t fixed_size(const std::string& type) {
  static const std::pair<const char*, std::uint64_t> kSizes[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
  for (const auto& [name, size] : kSizes) {
    if (type == name) return size;
  }
  return 0;
}

// OpenEXR reads a channel list up to its empty name, not up to its declared size, so the
// terminator must fall exactly at the declared end.
void read_channel_list(ExrHeaderReader& r, std::uint64_t size, ExrPart& part) {
  const std::uint64_t end = r.remaining() - size;
  for (;;) {
    if (r.remaining() <= end) r.fail("the channel list runs past its declared size");
    if (r.name().empty()) break;
    if (r.remaining() < end + 16) r.fail("the channel list runs past its declared size");
    const std::int32_t type = r.i32();  // 0 uint, 1 half, 2 float
    r.skip(4 + 4 + 4);                  // pLinear and reserved, x and y sampling
    part.pixel_bytes += type == 1 ? 2 : 4;
    ++part.channels;
  }
  if (r.remaining() != end) r.fail("the channel list ends before its declared size");
}

// OpenEXR sizes each string of a string vector, and a preview's pixels, from their own fields.
void check_string_vector(ExrHeaderReader& r, std::uint64_t size) {
  const std::uint64_t end = r.remaining() - size;
  while (r.remaining() > end) {
    if (r.remaining() < end + 4) r.fail("a string vector runs past its declared size");
    const std::int32_t length = r.i32();
    if (length < 0 || static_cast<std::uint64_t>(length) > r.remaining() - end) {
      r.fail("a string vector holds a string of " + std::to_string(length) +
             " bytes, more than its attribute has left");
    }
    r.skip(static_cast<std::uint64_t>(length));
  }
}

void check_preview(ExrHeaderReader& r, std::uint64_t size) {
  if (size < 8) r.fail("a preview image attribute is shorter than its size fields");
  const std::uint64_t w = r.u32(), h = r.u32();
  if (saturating_mul(saturating_mul(w, h), 4) != size - 8) {
    r.fail("a preview image of " + std::to_string(w) + "x" + std::to_string(h) +
           " pixels does not match its attribute's " + std::to_string(size) + " bytes");
  }
  r.skip(size - 8);
}

// OpenEXR allocates from the header before it reads any pixel: each attribute's declared size,
// the chunk offset table, one chunk's decoded pixels. Checking those against the file's size
// first keeps a few damaged or hostile bytes from asking for gigabytes. Everything else the
// header says is left to OpenEXR to check.
void screen_exr_header(const std::string& path) {
  std::error_code ec;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
  // A pipe has no size either, and OpenEXR could not seek in it to the offset table anyway.
  if (ec) throw InputError("cannot read G-buffer '" + path + "': cannot open: " + ec.message());
  ExrHeaderReader r(path, file_bytes);
  unsigned char magic[4] = {0, 0, 0, 0};
  if (file_bytes < 8) r.fail("not an OpenEXR file (too short)");
  r.bytes(magic, 4);
  if (magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01) {
    r.fail("not an OpenEXR file");
  }
  const std::uint32_t version = r.u32();
  const bool single_tiled = (version & 0x200) != 0;
  const bool single_deep = (version & 0x800) != 0;
  const bool multipart = (version & 0x1000) != 0;

  std::vector<ExrPart> parts;
  do {
    ExrPart part;
    part.tiled = !multipart && single_tiled;
    part.deep = !multipart && single_deep;
    for (;;) {
      const std::string name = r.name();
      if (name.empty()) break;
      const std::string type = r.name();
      const std::int32_t size = r.i32();
      std::string shown = name;  // messages must stay printable whatever the file holds
      for (char& c : shown) c = c >= 0x20 && c < 0x7f ? c : '?';
      if (size < 0 || static_cast<std::uint64_t>(size) > r.remaining()) {
        r.fail("header attribute '" + shown + "' declares " + std::to_string(size) +
               " bytes, but only " + std::to_string(r.remaining()) +
               " follow it; the file is truncated or its header is damaged");
      }
      const std::uint64_t n = static_cast<std::uint64_t>(size);
      const std::uint64_t fixed = fixed_size(type);
      if (fixed != 0 && n != fixed) {
        r.fail("header attribute '" + shown + "' of type " + type + " declares " +
               std::to_string(n) + " bytes instead of " + std::to_string(fixed) +
               "; the header is damaged");
      }
      if (name == "dataWindow" && type == "box2i") {
        const std::int64_t x0 = r.i32(), y0 = r.i32(), x1 = r.i32(), y1 = r.i32();
        part.has_window = true;
        part.width = x1 - x0 + 1;
        part.height = y1 - y0 + 1;
      } else if (type == "chlist") {
        ExrPart other;  // a channel list under another name is read just the same
        read_channel_list(r, n, name == "channels" ? part : other);
      } else if (type == "stringvector") {
        check_string_vector(r, n);
      } else if (type == "preview") {
        check_preview(r, n);
      } else if (type == "floatvector" && n % 4 != 0) {
        r.fail("a float vector attribute of " + std::to_string(n) + " bytes");
      } else if (name == "compression" && type == "compression") {
        part.compression = r.u8();
      } else if (name == "tiles" && type == "tiledesc") {
        part.tiled = true;
        part.tile_width = r.u32();
        part.tile_height = r.u32();
        r.skip(1);
      } else if (name == "type" && type == "string" && n <= 64) {
        std::string value(n, '\0');
        r.bytes(value.data(), n);
        part.deep = part.deep || value.find("deep") != std::string::npos;
        part.tiled = part.tiled || value.find("tile") != std::string::npos;
      } else {
        r.skip(n);
      }
    }
    parts.push_back(part);
  } while (multipart && !r.at_nul());

  const std::uint64_t budget =
      std::max(kAlwaysDecodedBytes, saturating_mul(file_bytes, kMaxCompressionRatio));
  std::uint64_t chunks = 0;
  for (const ExrPart& part : parts) {
    if (part.deep) r.fail("deep EXR files are not supported");
    if (!part.has_window || part.width <= 0 || part.height <= 0) continue;  // OpenEXR says why
    const std::uint64_t w = static_cast<std::uint64_t>(part.width);
    const std::uint64_t h = static_cast<std::uint64_t>(part.height);
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    if (saturating_mul(w, h) > kMaxSamples) r.fail(size + " is more than 2^31 samples");
    const std::uint64_t decoded = saturating_mul(w * h, part.pixel_bytes);
    const bool tiled = part.tiled && part.tile_width > 0 && part.tile_height > 0;
    const std::uint64_t lines = lines_per_chunk(part.compression);
    const std::uint64_t chunk =
        tiled ? saturating_mul(saturating_mul(part.tile_width, part.tile_height), part.pixel_bytes)
              : saturating_mul(w * lines, part.pixel_bytes);
    if (decoded > budget || chunk > budget) {
      r.fail("its header declares " + size + " with " + std::to_string(part.channels) +
             " channels (" + std::to_string(std::max(decoded, chunk)) +
             " bytes decoded), more than " + std::to_string(kMaxCompressionRatio) +
             " times the file's " + std::to_string(file_bytes) +
             " bytes; the file is truncated or its header is damaged");
    }
    chunks += tiled ? saturating_mul(ceil_div(w, part.tile_width), ceil_div(h, part.tile_height))
                    : ceil_div(h, lines);
  }
  // Every chunk has an 8-byte entry in the offset table that follows the headers.
  if (saturating_mul(chunks, 8) > r.remaining()) {
    r.fail("its header declares " + std::to_string(chunks) + " chunks, more than the " +
           std::to_string(r.remaining()) +
           " bytes after the header can index; the file is truncated or its header is damaged");
  }
}

}  // namespace

GBuffer load_gbuffer_exr(const std::string& path) {
  screen_exr_header(path);
  // Only the OpenEXR reader: ImageInput::open would hand a file that is not OpenEXR to every
  // other format's reader in turn, each parsing bytes that were never meant for it.
  auto in = OIIO::ImageInput::create("openexr");
  if (!in) {
    throw InputError("cannot read G-buffer '" + path + "': " + OIIO::geterror());
  }
  OIIO::ImageSpec opened;
  if (!in->open(path, opened)) {
    std::string err = in->geterror();
    if (err.empty()) err = OIIO::geterror();
    throw InputError("cannot read G-buffer '" + path + "': " + err);
  }
  const OIIO::ImageSpec spec = in->spec();
  if (spec.deep) {
    throw InputError("cannot read G-buffer '" + path + "': deep EXR files are not supported");
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1) {
    throw InputError("cannot read G-buffer '" + path + "': unusable size " +
                     std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                     std::to_string(spec.depth));
  }
  const std::uint64_t n =
      static_cast<std::uint64_t>(spec.width) * static_cast<std::uint64_t>(spec.height);
  if (n > kMaxSamples) {
    throw InputError("cannot read G-buffer '" + path + "': " + std::to_string(spec.width) + "x" +
                     std::to_string(spec.height) + " is more than 2^31 samples");
  }
  const std::uint64_t available = available_memory_bytes();
  if (available != 0 && n * kBytesPerSample > available) {
    throw InputError("cannot read G-buffer '" + path + "': " + std::to_string(spec.width) + "x" +
                     std::to_string(spec.height) + " needs " + std::to_string(n * kBytesPerSample) +
                     " bytes, more than the " + std::to_string(available) + " available");
  }

  const ChannelMap map = find_channels(spec);
  std::string missing;
  const char* p_names[3] = {"P.X", "P.Y", "P.Z"};
  const char* n_names[3] = {"N.X", "N.Y", "N.Z"};
  for (int a = 0; a < 3; ++a) {
    if (map.p[a] < 0) missing += std::string(missing.empty() ? "" : ", ") + p_names[a];
  }
  for (int a = 0; a < 3; ++a) {
    if (map.n[a] < 0) missing += std::string(missing.empty() ? "" : ", ") + n_names[a];
  }
  if (!missing.empty()) {
    throw InputError("G-buffer '" + path + "' lacks channel(s) " + missing +
                     " (or Blender's <layer>.Position.X/Y/Z and <layer>.Normal.X/Y/Z); it has: " +
                     channel_list(spec));
  }

  // Read as float, OpenImageIO scales integer channels into [0, 1].
  for (const int c : {map.p[0], map.p[1], map.p[2], map.n[0], map.n[1], map.n[2]}) {
    const OIIO::TypeDesc type = spec.channelformat(c);
    if (type.basetype != OIIO::TypeDesc::HALF && type.basetype != OIIO::TypeDesc::FLOAT) {
      throw InputError("G-buffer '" + path + "': channel '" + spec.channelnames[c] + "' holds " +
                       type.c_str() + " values; positions and normals must be half or float");
    }
  }

  GBuffer g;
  g.width = spec.width;
  g.height = spec.height;
  SampleBuffer& s = g.samples;
  const std::size_t count = static_cast<std::size_t>(n);
  std::vector<float>* p_dst[3] = {&s.px, &s.py, &s.pz};
  std::vector<float>* n_dst[3] = {&s.nx, &s.ny, &s.nz};
  for (int a = 0; a < 3; ++a) {
    p_dst[a]->resize(count);
    n_dst[a]->resize(count);
    read_channel(*in, path, map.p[a], OIIO::TypeDesc::FLOAT, p_dst[a]->data());
    read_channel(*in, path, map.n[a], OIIO::TypeDesc::FLOAT, n_dst[a]->data());
  }

  if (map.material >= 0) {
    s.material.resize(count);
    const OIIO::TypeDesc type = spec.channelformat(map.material);
    if (type.basetype == OIIO::TypeDesc::UINT32 || type.basetype == OIIO::TypeDesc::UINT16 ||
        type.basetype == OIIO::TypeDesc::UINT8) {
      read_channel(*in, path, map.material, OIIO::TypeDesc::UINT32, s.material.data());
    } else {
      std::vector<float> values(count);
      read_channel(*in, path, map.material, OIIO::TypeDesc::FLOAT, values.data());
      for (std::size_t i = 0; i < count; ++i) {
        const float v = values[i];
        if (!(v >= 0.0f) || !std::isfinite(v) || std::floor(v) != v || v > 4294967295.0f) {
          throw InputError("G-buffer '" + path + "': material at pixel (" +
                           std::to_string(i % static_cast<std::size_t>(g.width)) + ", " +
                           std::to_string(i / static_cast<std::size_t>(g.width)) + ") is " +
                           format_value(v) + ", not a non-negative integer");
        }
        s.material[i] = static_cast<std::uint32_t>(v);
      }
    }
  }

  if (map.alpha >= 0) {
    std::vector<float> alpha(count);
    read_channel(*in, path, map.alpha, OIIO::TypeDesc::FLOAT, alpha.data());
    s.mask.resize(count);
    for (std::size_t i = 0; i < count; ++i) s.mask[i] = alpha[i] == 0.0f ? 0 : 1;
  }
  in->close();
  return g;
}

void save_gbuffer_exr(const std::string& path, const GBuffer& gbuffer) {
  const SampleBuffer& s = gbuffer.samples;
  if (gbuffer.width <= 0 || gbuffer.height <= 0) {
    throw InputError("cannot write G-buffer '" + path + "': size " + std::to_string(gbuffer.width) +
                     "x" + std::to_string(gbuffer.height) + " is empty");
  }
  const std::size_t n =
      static_cast<std::size_t>(gbuffer.width) * static_cast<std::size_t>(gbuffer.height);
  const bool sizes_match = s.px.size() == n && s.py.size() == n && s.pz.size() == n &&
                           s.nx.size() == n && s.ny.size() == n && s.nz.size() == n;
  if (!sizes_match || (!s.material.empty() && s.material.size() != n) ||
      (!s.mask.empty() && s.mask.size() != n)) {
    throw InputError("cannot write G-buffer '" + path + "': the sample arrays do not all hold " +
                     std::to_string(gbuffer.width) + "x" + std::to_string(gbuffer.height) +
                     " samples");
  }

  const bool has_material = !s.material.empty();
  const bool has_alpha = !s.mask.empty();
  const int channels = 6 + (has_material ? 1 : 0) + (has_alpha ? 1 : 0);
  OIIO::ImageSpec spec(gbuffer.width, gbuffer.height, channels, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"};
  spec.channelformats.assign(6, OIIO::TypeDesc::FLOAT);
  // uint32 keeps every index exact; float would round above 2^24.
  if (has_material) {
    spec.channelnames.push_back("material");
    spec.channelformats.push_back(OIIO::TypeDesc::UINT32);
  }
  spec.alpha_channel = -1;
  if (has_alpha) {
    spec.channelnames.push_back("A");
    spec.channelformats.push_back(OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = channels - 1;
  }
  spec.attribute("compression", "zip");

  // Every channel is 4 bytes wide, so one 32-bit word per channel holds the native pixel layout.
  std::vector<std::uint32_t> words(n * static_cast<std::size_t>(channels));
  const std::vector<float>* planes[6] = {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz};
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t* px = &words[i * static_cast<std::size_t>(channels)];
    for (int c = 0; c < 6; ++c) std::memcpy(&px[c], &(*planes[c])[i], sizeof(float));
    int c = 6;
    if (has_material) px[c++] = s.material[i];
    if (has_alpha) {
      const float a = s.mask[i] ? 1.0f : 0.0f;
      std::memcpy(&px[c], &a, sizeof(float));
    }
  }

  // TypeUnknown: the data is in the file's per-channel formats.
  write_image_atomically(path, "cannot write G-buffer", ".exr", spec, OIIO::TypeDesc::UNKNOWN,
                         words.data());
}

}  // namespace clshade
