// A run's program caches, clshade's and PoCL's, in a temporary directory removed at its end
// (clshade-bench --specialisation).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clshade::bench {

// The machine's real caches stay untouched: clshade's disk cache and PoCL's kernel cache both
// live in a temporary directory for the run. PoCL reads POCL_CACHE_DIR when the platform starts,
// so this must exist before the first Context; clshade reads CLSHADE_CACHE_DIR at each lookup.
class TemporaryCaches {
 public:
  TemporaryCaches();
  ~TemporaryCaches();
  TemporaryCaches(const TemporaryCaches&) = delete;
  TemporaryCaches& operator=(const TemporaryCaches&) = delete;

  const std::string& clshade_dir() const { return clshade_dir_; }
  const std::string& pocl_dir() const { return pocl_dir_; }

 private:
  void set(const std::string& name, const std::string& value);
  std::string root_, clshade_dir_, pocl_dir_;
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

}  // namespace clshade::bench
