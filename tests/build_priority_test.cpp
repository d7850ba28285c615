// BuildPriority (host/lib/build_priority.hpp): a helper's build starts at the lowest priority
// and rises to the session's own nice value after a grace period, so that frames lose nothing
// to a build that fits in their idle time and a busy machine still gets its specialised kernel.
// The changes go through an injected setter here, which records them; set_session_nice, the
// real one, is tried in a session of its own.
#include "build_priority.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace clshade {
namespace {

using namespace std::chrono_literals;

// Every value the setter was asked for, and when, with scripted answers.
class Recorder {
 public:
  // The first `busy` attempts of each value are refused as Busy; `unsupported` refuses all.
  explicit Recorder(int busy = 0, bool unsupported = false)
      : busy_(busy), unsupported_(unsupported), start_(std::chrono::steady_clock::now()) {}
  BuildPriority::Setter setter() {
    return [this](int nice) {
      std::lock_guard<std::mutex> lock(mutex_);
      calls_.push_back({nice, std::chrono::steady_clock::now() - start_});
      if (unsupported_) return NiceChange::Unsupported;
      if (refused_[nice]++ < busy_) return NiceChange::Busy;
      done_.push_back(nice);
      return NiceChange::Done;
    };
  }
  std::vector<int> done() {
    std::lock_guard<std::mutex> lock(mutex_);
    return done_;
  }
  std::size_t calls() {
    std::lock_guard<std::mutex> lock(mutex_);
    return calls_.size();
  }
  // When the setter was first asked for `nice`, after construction of the recorder.
  std::chrono::steady_clock::duration first_call_of(int nice) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& c : calls_)
      if (c.nice == nice) return c.at;
    return std::chrono::steady_clock::duration::max();
  }
  // Waits up to a minute (a loaded machine) for `n` changes done.
  bool wait_for_done(std::size_t n) {
    for (int i = 0; i < 6000; ++i) {
      if (done().size() >= n) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

 private:
  struct Call {
    int nice;
    std::chrono::steady_clock::duration at;
  };
  std::mutex mutex_;
  std::vector<Call> calls_;
  std::vector<int> done_;
  int refused_[20] = {};
  int busy_;
  bool unsupported_;
  std::chrono::steady_clock::time_point start_;
};

TEST(BuildPriority, ABuildShorterThanItsGraceStaysAtTheLowestPriority) {
  Recorder r;
  { const BuildPriority build(5, std::chrono::hours(1), r.setter()); }
  // Lowered before the build, and never raised: the destructor must not wait out the hour.
  EXPECT_EQ(r.done(), (std::vector<int>{BuildPriority::kLowest}));
}

TEST(BuildPriority, ALongerBuildRisesToTheSessionsNiceAfterItsGrace) {
  Recorder r;
  const BuildPriority build(5, 50ms, r.setter());
  ASSERT_TRUE(r.wait_for_done(2));
  EXPECT_EQ(r.done(), (std::vector<int>{BuildPriority::kLowest, 5}));
  // Never before the grace: a build that fits in it must not take the frames' share.
  EXPECT_GE(r.first_call_of(5), 50ms);
}

TEST(BuildPriority, ChangesTheKernelRefusesForNowAreTriedAgain) {
  // Linux allows one autogroup change per 100 ms on the whole machine: other helpers' changes
  // make ours wait, and both of ours must still happen, in order.
  Recorder r(3);
  const BuildPriority build(0, 20ms, r.setter());
  ASSERT_TRUE(r.wait_for_done(2));
  EXPECT_EQ(r.done(), (std::vector<int>{BuildPriority::kLowest, 0}));
  EXPECT_EQ(r.calls(), 8u);  // three refusals and a success, for each value
}

TEST(BuildPriority, StopsAtOnceWhereThereAreNoAutogroups) {
  Recorder r(0, true);
  { const BuildPriority build(5, 10ms, r.setter()); }
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(r.calls(), 1u);  // the first refusal says there is nothing to change, ever
  EXPECT_TRUE(r.done().empty());
}

TEST(BuildPriority, LeavesASessionAtTheLowestPriorityAlone) {
  // The one-shot tool's helper runs at 19 throughout (CLSHADE_BUILDER_NICE=19): nothing to ramp.
  Recorder r;
  { const BuildPriority build(BuildPriority::kLowest, 1ms, r.setter()); }
  EXPECT_EQ(r.calls(), 0u);
}

// The real setter, in a child that has a session of its own: its autogroup reads back the value
// set. Where the kernel has no autogroups there is nothing to read or set, and the setter must
// say so rather than pretend.
TEST(BuildPriority, SetSessionNiceChangesThisSessionsAutogroup) {
  std::ifstream probe("/proc/self/autogroup");
  if (!probe) {
    EXPECT_EQ(set_session_nice(5), NiceChange::Unsupported);
    return;
  }
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::setsid() < 0) ::_exit(10);
    // Another process may have changed an autogroup within the last 100 ms: two seconds of tries.
    if (set_session_nice_retrying(7, 200) != NiceChange::Done) ::_exit(11);
    char line[128] = {};
    const int fd = ::open("/proc/self/autogroup", O_RDONLY);
    const ssize_t n = fd < 0 ? -1 : ::read(fd, line, sizeof line - 1);
    // "/autogroup-<id> nice <value>\n"
    ::_exit(n > 0 && std::strstr(line, " nice 7\n") != nullptr ? 0 : 12);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  // 10: no session of its own; 11: the change was not made; 12: the autogroup says otherwise.
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace clshade
