// parallel_for (host/lib/parallel.hpp), the loop under the input scan, culling and staging: every
// index once, whoever runs it, from several callers at once, nested, and in a forked child,
// where the pool's threads do not exist.
#include "parallel.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace clshade {
namespace {

// How often each index of [0, count) was visited; empty ranges and ranges past the end fail.
std::vector<int> visits(std::size_t count) {
  std::vector<std::atomic<int>> seen(count);
  std::atomic<int> bad_ranges{0};
  parallel_for(count, [&](std::size_t b, std::size_t e) {
    if (b >= e || e > count) bad_ranges.fetch_add(1);
    for (std::size_t i = b; i < e && i < count; ++i) seen[i].fetch_add(1);
  });
  EXPECT_EQ(bad_ranges.load(), 0);
  std::vector<int> out(count);
  for (std::size_t i = 0; i < count; ++i) out[i] = seen[i].load();
  return out;
}

TEST(ParallelFor, VisitsEveryIndexExactlyOnce) {
  // Counts below, at and above the number of pieces a call is cut into (8 per host thread).
  for (std::size_t count : {0u, 1u, 2u, 3u, 15u, 16u, 17u, 64u, 1000u, 65537u}) {
    const std::vector<int> v = visits(count);
    for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(v[i], 1) << "index " << i << " of " << count;
  }
}

TEST(ParallelFor, ReturnsOnlyWhenEveryPieceIsDone) {
  // Each piece writes its indices after a pause; the caller must see all of them on return,
  // whichever thread ran which piece.
  for (int round = 0; round < 20; ++round) {
    std::vector<int> out(256, 0);
    parallel_for(out.size(), [&](std::size_t b, std::size_t e) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      for (std::size_t i = b; i < e; ++i) out[i] = static_cast<int>(i) + 1;
    });
    for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], static_cast<int>(i) + 1);
  }
}

TEST(ParallelFor, CallersOnSeveralThreadsEachGetTheirOwnRange) {
  // Concurrent calls replace one another as the pool's current task: each must still cover its
  // own range and nothing of another's.
  constexpr int kCallers = 6;
  std::vector<std::thread> callers;
  std::atomic<int> failures{0};
  for (int c = 0; c < kCallers; ++c) {
    callers.emplace_back([c, &failures] {
      for (int round = 0; round < 50; ++round) {
        const std::size_t count = 100 + 37 * c + round;
        std::vector<std::atomic<int>> seen(count);
        parallel_for(count, [&](std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) seen[i].fetch_add(1);
        });
        for (std::size_t i = 0; i < count; ++i)
          if (seen[i].load() != 1) failures.fetch_add(1);
      }
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(ParallelFor, NestedCallsComplete) {
  std::atomic<long> sum{0};
  parallel_for(16, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      parallel_for(100, [&](std::size_t b2, std::size_t e2) {
        for (std::size_t j = b2; j < e2; ++j) sum.fetch_add(static_cast<long>(i * 100 + j));
      });
  });
  // The sum of 0 .. 1599.
  EXPECT_EQ(sum.load(), 1599L * 1600L / 2);
}

TEST(ParallelFor, WorksInAForkedChildWithoutThePoolsThreads) {
  (void)visits(100);  // the pool exists in the parent before the fork
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::alarm(20);  // a call waiting for threads that do not exist would hang: fail instead
    std::vector<int> out(10000, 0);
    parallel_for(out.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) out[i] += 1;
    });
    for (int v : out)
      if (v != 1) ::_exit(1);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the child did not finish (signal "
                                 << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace clshade
