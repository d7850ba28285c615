// Writing an image file so that no reader sees a partial one: shared by the image and G-buffer
// writers.
#pragma once

#include <OpenImageIO/imageio.h>

#include <string>

namespace clshade {

// Writes the whole image through OpenImageIO to a temporary file beside `path` (so that the
// rename stays on one file system), then renames it over `path`; a failure removes the temporary
// and leaves `path` as it was. `extension` (".exr", ".png") ends the temporary's name, because
// OpenImageIO picks the writer from it. Throws InputError "<what> '<path>': <reason>", which
// names `path` and never the temporary.
void write_image_atomically(const std::string& path, const std::string& what,
                            const std::string& extension, const OIIO::ImageSpec& spec,
                            OIIO::TypeDesc format, const void* data);

}  // namespace clshade
