// One Context shared by several threads. Its calls run one at a time, in the order they take
// its lock; a Shader is a cheap handle on it, so each thread may have its own or share one.
#include <clshade/clshade.hpp>
#include <cmath>
#include <exception>
#include <thread>
#include <vector>

int main() {
  const clshade::Context context;
  const clshade::Scene scene = clshade::embedded_scene("default");
  clshade::SampleBuffer samples;  // a ring of samples on the ground, facing up
  samples.resize(4096);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples.px[i] = 2.0f * std::cos(0.01f * static_cast<float>(i));
    samples.pz[i] = 2.0f * std::sin(0.01f * static_cast<float>(i));
    samples.ny[i] = 1.0f;
  }

  std::vector<clshade::OutputBuffer> out(4);
  std::vector<std::exception_ptr> errors(out.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < out.size(); ++t) {
    threads.emplace_back([&, t] {
      try {
        out[t].resize(samples.size());
        clshade::Shader(context).shade(scene, samples.view(), out[t].view());
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  // The same call gives the same bits whichever thread makes it.
  for (const clshade::OutputBuffer& o : out)
    if (o.rgb != out[0].rgb) return 1;
  return 0;
}
