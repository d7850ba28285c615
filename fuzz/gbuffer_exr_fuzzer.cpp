// libFuzzer target for the OpenEXR G-buffer loader: the input becomes a file, since OpenImageIO
// reads files. Rejecting it with InputError is the expected outcome; libFuzzer reports anything
// else: a crash, a sanitizer finding, a leak, a timeout, an allocation over -malloc_limit_mb, or
// another exception escaping (which aborts).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"

namespace {

// One file per process, rewritten for every input; removed at exit.
class InputFile {
 public:
  InputFile() {
    const char* tmp = std::getenv("TMPDIR");
    path_ = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/clshade-gbuffer-fuzz-" +
            std::to_string(::getpid()) + ".exr";
  }
  ~InputFile() { std::remove(path_.c_str()); }

  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) ||
        std::fclose(f) != 0) {
      std::perror(path_.c_str());
      std::abort();
    }
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static InputFile file;
  try {
    const clshade::GBuffer g = clshade::load_gbuffer_exr(file.write(data, size));
    const std::size_t n = static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height);
    if (g.width <= 0 || g.height <= 0 || g.samples.size() != n) {
      std::fprintf(stderr, "loaded a %dx%d G-buffer with %zu samples\n", g.width, g.height,
                   g.samples.size());
      std::abort();
    }
  } catch (const clshade::InputError&) {
  }
  return 0;
}
