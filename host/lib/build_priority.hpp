// The priority of clshade-builder's session while it builds one program.
//
// Where Linux groups processes by session for scheduling (autogroups), the helper runs in a
// session of its own, and its build competes with the caller's frames as one group against
// another. A build starts at the lowest priority, nice 19: a frame loop that leaves a core idle
// part of the time gives the build that time and loses next to nothing. If the build is still
// running after the grace period, the session rises to the nice value it was started with, so
// that a loop that keeps every core busy still gets its specialised kernel within the grace
// period plus one build at that value (docs/PERFORMANCE.md has the measurements).
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace clshade {

// What one attempt to set the session's nice value came to.
enum class NiceChange {
  Done,
  Busy,         // refused for now (Linux allows one change per 100 ms on the whole machine)
  Unsupported,  // no autogroups here: nothing to change, now or later
};

// Sets the nice value of the calling process's autogroup (/proc/self/autogroup).
NiceChange set_session_nice(int nice);
// The same, tried again every 10 ms while it is Busy, at most `tries` times in all.
NiceChange set_session_nice_retrying(int nice, int tries);

// One build: lowers the session at construction, raises it to `raised_nice` once `grace` has
// passed, from a thread of its own; the destructor (the build is done) stops that thread and
// leaves the session as it is, since a helper between builds only waits. Changes refused as Busy
// are tried again every 10 ms, for at most half a second each. Nothing is done where
// raised_nice is already the lowest priority.
class BuildPriority {
 public:
  static constexpr int kLowest = 19;
  using Setter = std::function<NiceChange(int nice)>;

  BuildPriority(int raised_nice, std::chrono::milliseconds grace, Setter set = set_session_nice);
  ~BuildPriority();
  BuildPriority(const BuildPriority&) = delete;
  BuildPriority& operator=(const BuildPriority&) = delete;

 private:
  // Tries until Done, Unsupported, the stop or the retry budget; false unless Done.
  bool apply(int nice, std::unique_lock<std::mutex>& lock);
  void run(int raised_nice, std::chrono::steady_clock::time_point raise_at, bool lowered);

  Setter set_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace clshade
