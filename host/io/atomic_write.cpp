#include "atomic_write.hpp"

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include "clshade/errors.hpp"

namespace clshade {

namespace {

// "<name>.tmp-<pid>-<random><extension>" beside `path`. The target's name is shortened as needed
// so that the temporary's stays within NAME_MAX: a target whose own name is near the limit would
// otherwise fail to open the temporary.
std::string temporary_path_for(const std::string& path, const std::string& extension) {
  std::random_device rd;
  std::ostringstream suffix;
  suffix << ".tmp-" << ::getpid() << '-' << std::hex << rd() << extension;
  const std::filesystem::path target(path);
  std::string name = target.filename().string();
  const std::size_t room = NAME_MAX - suffix.str().size();
  if (name.size() > room) name.resize(room);
  return (target.parent_path() / (name + suffix.str())).string();
}

// OpenImageIO's messages name the file it was asked to open: the temporary.
std::string with_users_path(std::string reason, const std::string& tmp, const std::string& path) {
  for (std::size_t at = reason.find(tmp); at != std::string::npos;
       at = reason.find(tmp, at + path.size()))
    reason.replace(at, tmp.size(), path);
  return reason;
}

}  // namespace

void write_image_atomically(const std::string& path, const std::string& what,
                            const std::string& extension, const OIIO::ImageSpec& spec,
                            OIIO::TypeDesc format, const void* data) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    const bool exists = fs::exists(dir, ec);
    throw InputError(what + " '" + path + "': '" + dir.string() + "' " +
                     (exists ? "is not a directory" : "does not exist; create it first"));
  }
  const std::string tmp = temporary_path_for(path, extension);
  auto fail = [&](const std::string& reason) {
    std::filesystem::remove(tmp, ec);
    throw InputError(what + " '" + path + "': " + with_users_path(reason, tmp, path));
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
