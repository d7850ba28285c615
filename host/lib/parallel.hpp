// A minimal fork-join loop for the host-side work of a shading call (culling, staging).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace clshade {

// Runs fn(begin, end) over [0, count) split into one contiguous slice per host thread (at most
// 8), the first on the calling thread, and returns when every slice is done. fn must not throw.
// The calling thread takes a slice rather than wait: with it waiting, the new threads of a call
// made just after a kernel sometimes shared a core. Measured on the 2-core AMD EPYC (AVX2,
// PoCL 3.1) with back-to-back Shader::shade calls of 4M planar samples, the input scan took 2.9
// to 3.8 ms (medians of three runs) against 3.7 to 4.9 ms, and at most 4.0 ms against 5.8.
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
  for (unsigned k = 1; k < threads; ++k) {
    const std::size_t b0 = std::min(count, k * per), b1 = std::min(count, b0 + per);
    if (b0 < b1) pool.emplace_back(fn, b0, b1);
  }
  fn(std::size_t{0}, std::min(count, per));
  for (std::thread& th : pool) th.join();
}

}  // namespace clshade
