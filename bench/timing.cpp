#include "timing.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace clshade::bench {

Summary Summary::of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  Summary s;
  s.min = values.front();
  s.max = values.back();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Progress::Progress(std::size_t total_steps, bool enabled)
    : total_(total_steps),
      enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::step(const std::string& label) {
  if (!label_.empty()) ++done_;
  label_ = label;
  draw();
}

void Progress::finish() {
  if (drawn_) std::fputs("\r\033[K", stderr);
  drawn_ = false;
  enabled_ = false;
}

void Progress::draw() {
  if (!enabled_ || seconds_since(start_) < 1.0) return;
  constexpr int kWidth = 30;
  const double frac = total_ ? std::min(1.0, static_cast<double>(done_) / total_) : 1.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(filled, '#');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r\033[K[%s] %3d%% %.0fs  %.60s", bar.c_str(),
               static_cast<int>(frac * 100.0), seconds_since(start_), label_.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace clshade::bench
