// G-buffers as OpenEXR files: world positions and normals, optional material indices and mask.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"

namespace clshade {
namespace {

constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 31;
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

std::string temporary_path_for(const std::string& path) {
  std::random_device rd;
  std::ostringstream name;
  name << path << ".tmp-" << ::getpid() << '-' << std::hex << rd() << ".exr";
  return name.str();
}

}  // namespace

GBuffer load_gbuffer_exr(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    throw InputError("cannot read G-buffer '" + path + "': " + OIIO::geterror());
  }
  if (std::strcmp(in->format_name(), "openexr") != 0) {
    throw InputError("cannot read G-buffer '" + path + "': it is a " + in->format_name() +
                     " file, not OpenEXR");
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

  const std::string tmp = temporary_path_for(path);
  auto fail = [&](const std::string& reason) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw InputError("cannot write G-buffer '" + path + "': " + reason);
  };
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) fail(OIIO::geterror());
  if (!out->open(tmp, spec)) fail(out->geterror());
  // TypeUnknown: the data is in the file's per-channel formats.
  if (!out->write_image(OIIO::TypeDesc::UNKNOWN, words.data())) {
    const std::string err = out->geterror();
    out->close();
    out.reset();
    fail(err);
  }
  if (!out->close()) fail(out->geterror());
  out.reset();
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
}

}  // namespace clshade
