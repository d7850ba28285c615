// Writes the seed corpus of gbuffer_exr_fuzzer: tiny G-buffers in the layouts the loader accepts
// (ours and Blender's names; float, half and uint channels; scanline and tiled; several
// compressions; an offset data window) and truncated copies. Seeds start the fuzzer inside the
// EXR reader rather than at its magic number. Usage: make_gbuffer_corpus <directory>
//
// The files have no .exr suffix: the repository ignores *.exr outside tests/data, and the
// fuzzer writes every input to a file of its own anyway.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"

namespace fs = std::filesystem;

namespace {

struct Layout {
  const char* file;
  std::vector<std::string> names;
  OIIO::TypeDesc type;  // of every channel but "material" (uint32 where present)
  const char* compression;
  int tile = 0;  // 0: scanlines
  int x = 0, y = 0;
};

float value(int pixel, const std::string& channel) {
  if (channel == "material") return static_cast<float>(pixel % 3);
  if (channel == "A" || channel.find(".A") != std::string::npos) return pixel % 4 == 0 ? 0 : 1;
  return std::sin(static_cast<float>(pixel * 7 + channel.back()));
}

bool write_layout(const fs::path& path, const Layout& l, int w, int h) {
  const int nc = static_cast<int>(l.names.size());
  OIIO::ImageSpec spec(w, h, nc, l.type);
  spec.x = l.x;
  spec.y = l.y;
  spec.full_x = l.x;
  spec.full_y = l.y;
  spec.channelnames = l.names;
  spec.alpha_channel = -1;
  for (const std::string& n : l.names) {
    spec.channelformats.push_back(n == "material" ? OIIO::TypeDesc::UINT32 : l.type);
  }
  spec.attribute("compression", l.compression);
  if (l.tile > 0) {
    spec.tile_width = l.tile;
    spec.tile_height = l.tile;
  }
  // Every pixel's channels as float; write_image converts to each channel's format.
  std::vector<float> data(static_cast<std::size_t>(w) * h * nc);
  for (int i = 0; i < w * h; ++i) {
    for (int c = 0; c < nc; ++c) data[static_cast<std::size_t>(i) * nc + c] = value(i, l.names[c]);
  }
  auto out = OIIO::ImageOutput::create("openexr");
  if (!out || !out->open(path.string(), spec) ||
      !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), out ? out->geterror().c_str() : "no writer");
    return false;
  }
  return true;
}

void truncate_copy(const fs::path& from, const fs::path& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(to, std::ios::binary)
      << bytes.substr(0, static_cast<std::size_t>(bytes.size() * fraction));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <directory>\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir);

  // The library's own writer: float32 P and N, uint32 material, float A, zip.
  clshade::GBuffer g;
  g.width = 4;
  g.height = 4;
  g.samples.resize(16);
  g.samples.material.resize(16);
  g.samples.mask.resize(16);
  for (int i = 0; i < 16; ++i) {
    g.samples.px[i] = 0.25f * i;
    g.samples.py[i] = -1.0f * i;
    g.samples.pz[i] = 3.0f;
    g.samples.nx[i] = 0.0f;
    g.samples.ny[i] = 1.0f;
    g.samples.nz[i] = 0.0f;
    g.samples.material[i] = static_cast<std::uint32_t>(i % 2);
    g.samples.mask[i] = i % 5 != 0;
  }
  try {
    clshade::save_gbuffer_exr((dir / "saved-4x4.exr").string(), g);
    fs::rename(dir / "saved-4x4.exr", dir / "saved-4x4");
  } catch (const clshade::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }

  const std::vector<std::string> ours = {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"};
  std::vector<std::string> ours_material_alpha = ours;
  ours_material_alpha.push_back("material");
  ours_material_alpha.push_back("A");
  const std::vector<std::string> blender = {"ViewLayer.Combined.R", "ViewLayer.Combined.G",
                                            "ViewLayer.Combined.B", "ViewLayer.Combined.A",
                                            "ViewLayer.Position.X", "ViewLayer.Position.Y",
                                            "ViewLayer.Position.Z", "ViewLayer.Normal.X",
                                            "ViewLayer.Normal.Y",   "ViewLayer.Normal.Z"};
  const Layout layouts[] = {
      {"half-none-4x4", ours, OIIO::TypeDesc::HALF, "none"},
      {"float-tiled-piz-4x4", ours_material_alpha, OIIO::TypeDesc::FLOAT, "piz", 2},
      {"blender-half-rle-4x4", blender, OIIO::TypeDesc::HALF, "rle"},
      {"float-window-zips-3x2", ours, OIIO::TypeDesc::FLOAT, "zips", 0, -2, 5},
      {"half-pxr24-4x4", ours_material_alpha, OIIO::TypeDesc::HALF, "pxr24"},
      {"rgb-only-4x4", {"R", "G", "B"}, OIIO::TypeDesc::HALF, "zip"},
  };
  for (const Layout& l : layouts) {
    const bool small = std::strcmp(l.file, "float-window-zips-3x2") == 0;
    if (!write_layout(dir / l.file, l, small ? 3 : 4, small ? 2 : 4)) return 1;
  }

  truncate_copy(dir / "saved-4x4", dir / "truncated-saved-half", 0.5);
  truncate_copy(dir / "float-tiled-piz-4x4", dir / "truncated-tiled-90pct", 0.9);
  return 0;
}
