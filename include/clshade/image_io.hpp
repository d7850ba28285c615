// G-buffers and images on disk (OpenImageIO): clshade::io, find_package(clshade COMPONENTS io).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "clshade/samples.hpp"

namespace clshade {

// A G-buffer: planar samples in scanline order plus its size.
struct GBuffer {
  int width = 0;
  int height = 0;
  SampleBuffer samples;
};

// Reads an OpenEXR G-buffer: channels P.X P.Y P.Z and N.X N.Y N.Z (or Blender's
// <layer>.Position.X / <layer>.Normal.X), optional integer-valued `material`, optional `A`
// (A == 0 marks background). Throws InputError naming the file and listing the channels it has
// when required ones are missing.
GBuffer load_gbuffer_exr(const std::string& path);

// Writes a G-buffer with the channel names above (material and A included when present).
void save_gbuffer_exr(const std::string& path, const GBuffer& gbuffer);

struct ImageLayer {
  // 3 channels: "" for R,G,B; "diffuse" for diffuse.R, diffuse.G, diffuse.B.
  // 1 channel: the channel's whole name ("lights"); never empty.
  std::string prefix;
  const float* rgb = nullptr;  // interleaved, width * height * channels
  int channels = 3;            // 3 (an RGB layer) or 1 (a single channel)
};

// Writes an image chosen by extension: .exr (linear float32; every layer, channel names
// <prefix>.R/G/B, or <prefix> for a single-channel layer) or .png (first layer only, clamped to
// [0, 1], sRGB-encoded, 8-bit; a single-channel first layer is written as grey).
// Written to a temporary file beside `path`, then renamed: a failure leaves no partial file.
// Throws InputError for an unsupported extension, an unwritable path, or layers whose channel
// names would collide.
void write_image(const std::string& path, int width, int height,
                 const std::vector<ImageLayer>& layers);

// The sRGB transfer function applied to a linear value in [0, 1], then to an 8-bit code.
unsigned char srgb_encode_8bit(float linear);

}  // namespace clshade
