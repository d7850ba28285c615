// What Shader::shade and the device path (interop.cpp) share.
#pragma once

#include <chrono>

#include "clshade/shader.hpp"
#include "context_impl.hpp"
#include "plan.hpp"
#include "program_cache.hpp"

namespace clshade {

double seconds_since(std::chrono::steady_clock::time_point t0);
ShadeStats base_stats(const Plan& plan, std::size_t samples, std::size_t lights);

// The program a plan needs, with its plain kernel (and, when asked, its general kernel) launched
// once already; `seconds` is what getting it ready cost.
struct ReadyProgram {
  ProgramEntry* entry = nullptr;
  ProgramOrigin origin = ProgramOrigin::Memory;
  double build_seconds = 0.0;   // built from source or loaded from the disk cache
  double launch_seconds = 0.0;  // the driver's first-launch compile
  double seconds() const { return build_seconds + launch_seconds; }
};
ReadyProgram ready_program(Context::Impl& ctx, const Plan& plan, bool both_kernels);

}  // namespace clshade
