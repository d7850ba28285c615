// A minimal fork-join loop for the host-side work of a shading call (the input scan, culling,
// staging): parallel_for(count, fn) calls fn(begin, end) on pieces of [0, count) until every
// piece is done, on the calling thread and on the host threads of a process-wide pool.
//
// The pieces are claimed one at a time, and the calling thread claims them too: a call never
// waits for a thread to start, only for the pieces that a running thread has claimed. A
// contiguous slice per thread, as before, made a call as slow as its slowest thread, and a
// thread that shares its core (with a background build, say) could start milliseconds late.
// Measured on the 2-core AMD EPYC (AVX2, PoCL 3.1), clshade-bench --specialisation: while a
// helper process built a scene's specialised program, the time a frame of 1M samples spent
// outside its kernel was about 4.8 ms with the slices (1 ms without the build) and is about
// 1.4 ms with the pieces. The frames as a whole gained less (medians 1.97x the idle frames
// against 2.06x, three alternating runs): the helper's share of the machine goes to the
// kernel's time instead (docs/PERFORMANCE.md).
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace clshade {

namespace detail {

// One parallel_for call's pieces. Shared by the caller and the pool threads that take part; a
// thread that arrives once every piece is claimed leaves without touching `fn`.
struct ForTask {
  std::size_t count = 0, grain = 1;
  void (*call)(void*, std::size_t, std::size_t) = nullptr;
  void* fn = nullptr;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex m;
  std::condition_variable cv;

  void work() {
    for (;;) {
      const std::size_t b = next.fetch_add(grain);
      if (b >= count) return;
      const std::size_t e = std::min(count, b + grain);
      call(fn, b, e);
      if (done.fetch_add(e - b) + (e - b) == count) {
        std::lock_guard<std::mutex> lock(m);
        cv.notify_all();
      }
    }
  }
  void wait() {
    if (done.load() == count) return;
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return done.load() == count; });
  }
};

// The host threads besides the caller: created at the first call and never destroyed (a
// process that forks keeps working in its child, where they do not exist: the caller then
// does every piece itself). The newest task is the one they help with.
class HostPool {
 public:
  static HostPool& get() {
    static HostPool* pool = new HostPool;  // never destroyed: see above
    return *pool;
  }
  unsigned helpers() const { return helpers_; }
  void publish(const std::shared_ptr<ForTask>& task) {
    {
      std::lock_guard<std::mutex> lock(m_);
      task_ = task;
      ++generation_;
    }
    cv_.notify_all();
  }

 private:
  HostPool() {
    const unsigned threads =
        std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), 8u));
    for (unsigned k = 1; k < threads; ++k) {
      try {
        std::thread(&HostPool::serve, this).detach();
        ++helpers_;
      } catch (...) {
        break;  // no more threads: the callers do more of the work themselves
      }
    }
  }
  void serve() {
    unsigned long long seen = 0;
    for (;;) {
      std::shared_ptr<ForTask> task;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        task = task_;
      }
      if (task) task->work();
    }
  }

  std::mutex m_;
  std::condition_variable cv_;
  std::shared_ptr<ForTask> task_;
  unsigned long long generation_ = 0;
  unsigned helpers_ = 0;
};

}  // namespace detail

// fn(begin, end) over [0, count) in pieces, on this thread and the pool's; returns when every
// piece is done. fn must not throw, and must not depend on how [0, count) is cut.
template <typename Fn>
void parallel_for(std::size_t count, Fn fn) {
  if (count == 0) return;
  detail::HostPool& pool = detail::HostPool::get();
  if (pool.helpers() == 0 || count < 2) {
    fn(std::size_t{0}, count);
    return;
  }
  auto task = std::make_shared<detail::ForTask>();
  task->count = count;
  // Eight pieces a thread: a late or slowed thread holds up a call by one small piece at most.
  const std::size_t pieces = 8 * (std::size_t{pool.helpers()} + 1);
  task->grain = std::max<std::size_t>(1, (count + pieces - 1) / pieces);
  task->fn = &fn;
  task->call = [](void* f, std::size_t b, std::size_t e) { (*static_cast<Fn*>(f))(b, e); };
  pool.publish(task);
  task->work();
  task->wait();
}

}  // namespace clshade
