#include "atomic_write.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include "clshade/errors.hpp"

namespace clshade {

namespace {

std::string temporary_path_for(const std::string& path, const std::string& extension) {
  std::random_device rd;
  std::ostringstream name;
  name << path << ".tmp-" << ::getpid() << '-' << std::hex << rd() << extension;
  return name.str();
}

}  // namespace

void write_image_atomically(const std::string& path, const std::string& what,
                            const std::string& extension, const OIIO::ImageSpec& spec,
                            OIIO::TypeDesc format, const void* data) {
  const std::string tmp = temporary_path_for(path, extension);
  auto fail = [&](const std::string& reason) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw InputError(what + " '" + path + "': " + reason);
  };
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) fail(OIIO::geterror());
  if (!out->open(tmp, spec)) fail(out->geterror());
  if (!out->write_image(format, data)) {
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
