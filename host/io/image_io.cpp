// Images on disk: linear EXR with one channel group per layer, or 8-bit sRGB PNG.
#include "clshade/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>

#include "atomic_write.hpp"
#include "clshade/errors.hpp"

namespace clshade {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

unsigned char srgb_encode_8bit(float linear) {
  // NaN fails both comparisons, so it lands on 0.
  double v = linear > 0.0f ? static_cast<double>(linear) : 0.0;
  if (v > 1.0) v = 1.0;
  const double encoded = v < 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(std::clamp(encoded, 0.0, 1.0) * 255.0));
}

void write_image(const std::string& path, int width, int height,
                 const std::vector<ImageLayer>& layers) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".png") {
    throw InputError("cannot write '" + path + "': unsupported extension '" + ext +
                     "' (use .exr or .png)");
  }
  if (width <= 0 || height <= 0) {
    throw InputError("cannot write '" + path + "': image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " is empty");
  }
  if (layers.empty()) throw InputError("cannot write '" + path + "': no layers given");
  std::set<std::string> prefixes;
  std::vector<std::string> names;  // every EXR channel, in the order written
  for (const ImageLayer& layer : layers) {
    if (layer.rgb == nullptr) {
      throw InputError("cannot write '" + path + "': layer '" + layer.prefix + "' has no data");
    }
    if (layer.channels != 1 && layer.channels != 3) {
      throw InputError("cannot write '" + path + "': layer '" + layer.prefix + "' has " +
                       std::to_string(layer.channels) + " channels (use 1 or 3)");
    }
    if (layer.channels == 1 && layer.prefix.empty()) {
      throw InputError("cannot write '" + path + "': a single-channel layer needs a name");
    }
    if (!prefixes.insert(layer.prefix).second) {
      throw InputError("cannot write '" + path + "': layer '" + layer.prefix + "' given twice");
    }
    if (layer.channels == 1) {
      names.push_back(layer.prefix);
    } else {
      const std::string p = layer.prefix.empty() ? "" : layer.prefix + ".";
      for (const char* c : {"R", "G", "B"}) names.push_back(p + c);
    }
  }
  // A single channel named "R" or "diffuse.G" would collide with an RGB layer's.
  if (std::set<std::string>(names.begin(), names.end()).size() != names.size()) {
    throw InputError("cannot write '" + path + "': two layers give the same channel name");
  }
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);

  if (ext == ".png") {
    const ImageLayer& first = layers[0];
    std::vector<unsigned char> codes(pixels * 3);
    for (std::size_t i = 0; i < codes.size(); ++i) {
      codes[i] = srgb_encode_8bit(first.channels == 3 ? first.rgb[i] : first.rgb[i / 3]);
    }
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    write_image_atomically(path, "cannot write", ext, spec, OIIO::TypeDesc::UINT8, codes.data());
    return;
  }

  const std::size_t channels = names.size();
  OIIO::ImageSpec spec(width, height, static_cast<int>(channels), OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  // Without an unprefixed layer OIIO would otherwise guess an alpha channel.
  spec.alpha_channel = -1;
  spec.attribute("compression", "zip");
  spec.attribute("oiio:ColorSpace", "Linear");
  std::vector<float> interleaved(pixels * channels);
  std::size_t first_channel = 0;
  for (const ImageLayer& layer : layers) {
    const std::size_t k = static_cast<std::size_t>(layer.channels);
    for (std::size_t i = 0; i < pixels; ++i) {
      for (std::size_t c = 0; c < k; ++c) {
        interleaved[i * channels + first_channel + c] = layer.rgb[i * k + c];
      }
    }
    first_channel += k;
  }
  write_image_atomically(path, "cannot write", ext, spec, OIIO::TypeDesc::FLOAT,
                         interleaved.data());
}

}  // namespace clshade
