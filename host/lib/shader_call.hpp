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

// The program of a role under a plan, with its kernel launched once already.
struct ReadyProgram {
  ProgramEntry* entry = nullptr;
  ProgramOrigin origin = ProgramOrigin::Memory;
  double build_seconds = 0.0;   // built from source or loaded from the disk cache
  double launch_seconds = 0.0;  // the driver's first-launch compile
  double seconds() const { return build_seconds + launch_seconds; }
};
ReadyProgram ready_program(Context::Impl& ctx, const Plan& plan, KernelRole role);

// A program the call built goes to the disk cache by way of a helper process, which finds it in
// the driver's own cache, so that storing it costs the call nothing. Nothing happens without a
// helper (CLSHADE_BUILDER "thread" or "wait"): Shader::prepare stores then.
void store_in_background(Context::Impl& ctx, const Plan& plan, const ReadyProgram& r,
                         KernelRole role);

// The plain kernel a call shades with under its specialisation policy: the plan's own, or, for
// Specialise::WhenReady while the specialised program is not ready, the generic one (with its
// plan), the specialised one then building in the background (background.hpp).
struct PlainChoice {
  ReadyProgram program;
  Plan plan;
  bool specialised = false;
};
PlainChoice plain_program(Context::Impl& ctx, const Plan& plan, Specialise policy);

}  // namespace clshade
