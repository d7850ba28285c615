// A run's program caches in a temporary directory, and the environment put back after it.
#include "temporary_caches.hpp"

#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace clshade::bench {

TemporaryCaches::TemporaryCaches() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "clshade-bench-cache-XXXXXX").string();
  if (!mkdtemp(pattern.data()))
    throw std::runtime_error("cannot create a temporary cache directory in " +
                             std::filesystem::temp_directory_path().string());
  root_ = pattern;
  clshade_dir_ = root_ + "/clshade";
  pocl_dir_ = root_ + "/pocl";
  std::filesystem::create_directories(clshade_dir_);
  std::filesystem::create_directories(pocl_dir_);
  set("CLSHADE_CACHE_DIR", clshade_dir_);
  set("POCL_CACHE_DIR", pocl_dir_);
}

TemporaryCaches::~TemporaryCaches() {
  for (const auto& [name, value] : saved_) {
    if (value)
      setenv(name.c_str(), value->c_str(), 1);
    else
      unsetenv(name.c_str());
  }
  std::error_code ignored;
  std::filesystem::remove_all(root_, ignored);
}

void TemporaryCaches::set(const std::string& name, const std::string& value) {
  const char* old = std::getenv(name.c_str());
  saved_.emplace_back(name, old ? std::optional<std::string>(old) : std::nullopt);
  setenv(name.c_str(), value.c_str(), 1);
}

}  // namespace clshade::bench
