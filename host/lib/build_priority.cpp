#include "build_priority.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <utility>

namespace clshade {

NiceChange set_session_nice(int nice) {
  const int fd = ::open("/proc/self/autogroup", O_WRONLY | O_CLOEXEC);
  if (fd < 0) return NiceChange::Unsupported;
  const std::string text = std::to_string(nice);
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int err = errno;
  ::close(fd);
  if (n == static_cast<ssize_t>(text.size())) return NiceChange::Done;
  return n < 0 && err == EAGAIN ? NiceChange::Busy : NiceChange::Unsupported;
}

namespace {
constexpr std::chrono::milliseconds kRetryEvery{10};
constexpr int kTries = 50;  // half a second of retries for one change
}  // namespace

NiceChange set_session_nice_retrying(int nice, int tries) {
  NiceChange c = set_session_nice(nice);
  for (int i = 1; i < tries && c == NiceChange::Busy; ++i) {
    std::this_thread::sleep_for(kRetryEvery);
    c = set_session_nice(nice);
  }
  return c;
}

BuildPriority::BuildPriority(int raised_nice, std::chrono::milliseconds grace, Setter set)
    : set_(std::move(set)) {
  if (raised_nice >= kLowest) return;
  const auto raise_at = std::chrono::steady_clock::now() + grace;
  // Lowered before the build starts where the kernel allows it at once; otherwise the thread
  // tries again.
  const NiceChange first = set_(kLowest);
  if (first == NiceChange::Unsupported) return;
  thread_ = std::thread([this, raised_nice, raise_at, first] {
    run(raised_nice, raise_at, first == NiceChange::Done);
  });
}

BuildPriority::~BuildPriority() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool BuildPriority::apply(int nice, std::unique_lock<std::mutex>& lock) {
  for (int i = 0; i < kTries && !stop_; ++i) {
    lock.unlock();
    const NiceChange c = set_(nice);
    lock.lock();
    if (c == NiceChange::Done) return true;
    if (c == NiceChange::Unsupported) return false;
    wake_.wait_for(lock, kRetryEvery, [this] { return stop_; });
  }
  return false;
}

void BuildPriority::run(int raised_nice, std::chrono::steady_clock::time_point raise_at,
                        bool lowered) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!lowered && !apply(kLowest, lock)) return;
  if (wake_.wait_until(lock, raise_at, [this] { return stop_; })) return;
  apply(raised_nice, lock);
}

}  // namespace clshade
