// Which background builder a call uses, and at what priority: read from the environment at each
// call (background.hpp).
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <system_error>

#include "background.hpp"
#include "clshade/errors.hpp"

namespace clshade {

namespace {

std::mutex set_helper_mutex;
std::string& set_helper() {
  static auto* path = new std::string();  // leaked: read by helpers' spawns until exit
  return *path;
}

// The helper set_background_builder_path named, then where an install puts it, then where the
// build put it (CMakeLists.txt sets both).
std::string default_helper() {
  {
    std::lock_guard<std::mutex> lock(set_helper_mutex);
    if (!set_helper().empty()) return set_helper();
  }
#ifdef CLSHADE_BUILDER_INSTALLED
  if (is_executable(CLSHADE_BUILDER_INSTALLED)) return CLSHADE_BUILDER_INSTALLED;
#endif
#ifdef CLSHADE_BUILDER_BUILD_TREE
  if (is_executable(CLSHADE_BUILDER_BUILD_TREE)) return CLSHADE_BUILDER_BUILD_TREE;
#endif
  return {};
}

// CLSHADE_BUILDER_NICE: a whole number from 0 to 19 (`given` then); anything else is reported
// once on stderr and read as 0.
int builder_session_nice(bool& given) {
  given = false;
  const char* v = std::getenv("CLSHADE_BUILDER_NICE");
  if (!v || !*v) return 0;
  const std::string s = v;
  if (s.size() <= 2 && s.find_first_not_of("0123456789") == std::string::npos) {
    const int n = std::stoi(s);
    given = n <= 19;
    if (given) return n;
  }
  static std::atomic<bool> warned{false};
  if (!warned.exchange(true))
    std::cerr << "clshade: warning: CLSHADE_BUILDER_NICE='" << v
              << "' is not a whole number from 0 to 19; the background builds run at the "
                 "default\n";
  return 0;
}

}  // namespace

void set_background_builder_path(const std::string& path) {
  if (!path.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec) || !is_executable(path))
      throw InputError("set_background_builder_path: '" + path +
                       "' is not an executable file; name the clshade-builder that came with "
                       "the library, or pass \"\" for the default places");
  }
  std::lock_guard<std::mutex> lock(set_helper_mutex);
  set_helper() = path;
}

std::string background_builder_path() {
  const BuilderSetting s = builder_setting();
  return s.mode == BuildMode::Process ? s.helper : std::string();
}

bool is_executable(const std::string& path) {
  return !path.empty() && ::access(path.c_str(), X_OK) == 0;
}

BuilderSetting builder_setting() {
  BuilderSetting s;
  s.session_nice = builder_session_nice(s.session_nice_given);
  const char* v = std::getenv("CLSHADE_BUILDER");
  const std::string value = v ? v : "";
  if (value == "wait") {
    s.mode = BuildMode::Wait;
  } else if (value == "thread") {
    s.mode = BuildMode::Thread;
  } else {
    s.helper = value.empty() ? default_helper() : value;
  }
  return s;
}

}  // namespace clshade
