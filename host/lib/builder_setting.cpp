// Which background builder a call uses, and at what priority: read from the environment at each
// call (background.hpp).
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <string>

#include "background.hpp"

namespace clshade {

namespace {

// Where an install puts the helper, then where the build put it (CMakeLists.txt sets both).
std::string default_helper() {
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
