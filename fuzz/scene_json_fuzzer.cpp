// libFuzzer target for the JSON scene loader. Rejecting the input with InputError is the
// expected outcome; libFuzzer reports anything else: a crash, a sanitizer finding, a leak, a
// timeout, an allocation over -malloc_limit_mb, or another exception escaping (which aborts).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "clshade/errors.hpp"
#include "clshade/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<clshade::Scene> scene;
  try {
    scene.emplace(clshade::Scene::from_json_string(text, "fuzz.json"));
  } catch (const clshade::InputError&) {
    return 0;
  }
  // scene_to_json promises that a loaded scene writes back to text that loads as the same scene;
  // outside the try, so that an InputError here is reported too.
  const std::string written = clshade::scene_to_json(scene->desc());
  const clshade::Scene back = clshade::Scene::from_json_string(written, "round-trip.json");
  if (clshade::scene_to_json(back.desc()) != written) {
    std::fprintf(stderr, "round trip changed the scene:\n%s\n", written.c_str());
    std::abort();
  }
  return 0;
}
