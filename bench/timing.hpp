// Repetition statistics and the progress bar.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace clshade::bench {

struct Summary {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;

  // The median of an even count is the mean of the two middle values. `values` must not be
  // empty.
  static Summary of(std::vector<double> values);
  Summary scaled(double factor) const { return {median * factor, min * factor, max * factor}; }
};

double seconds_since(std::chrono::steady_clock::time_point t0);

// A one-line bar on stderr, drawn only when stderr is a terminal and only once the run has
// lasted a second, so short runs, pipes and logs stay clean.
class Progress {
 public:
  Progress(std::size_t total_steps, bool enabled);
  ~Progress();
  void add_steps(std::size_t n) { total_ += n; }
  // Names the work about to start, then counts it as done once the next call comes.
  void step(const std::string& label);
  void finish();

 private:
  void draw();
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool drawn_ = false;
  std::string label_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace clshade::bench
