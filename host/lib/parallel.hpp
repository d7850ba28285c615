// A minimal fork-join loop for the host-side work of a shading call (culling, staging).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace clshade {

// Runs fn(begin, end) over [0, count) split into one contiguous slice per host thread (at most
// 8), and returns when every slice is done. fn must not throw.
template <typename Fn>
void parallel_for(std::size_t count, Fn fn) {
  const unsigned threads =
      std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), 8u));
  if (threads == 1 || count < 2) {
    fn(std::size_t{0}, count);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t per = (count + threads - 1) / threads;
  for (unsigned k = 0; k < threads; ++k) {
    const std::size_t b0 = std::min(count, k * per), b1 = std::min(count, b0 + per);
    if (b0 < b1) pool.emplace_back(fn, b0, b1);
  }
  for (std::thread& th : pool) th.join();
}

}  // namespace clshade
