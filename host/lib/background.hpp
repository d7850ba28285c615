// Background builds: the programs a call would rather not wait for (ShadeOptions::specialise
// WhenReady) are built while the calls shade with the generic kernel, and stored in the on-disk
// cache for later processes. A helper process (clshade-builder) does the work where it can: an
// OpenCL driver such as PoCL compiles under one process-wide lock that its kernel launches take
// too, so a compile on a thread of this process would stall the frames it is meant to spare.
// A thread of this process does it where no helper can run (none installed, no disk cache to
// hand the program over through, a device the helper cannot open). The Contexts of a process
// share one helper per executable, device and environment (helper_process.hpp), which builds
// their jobs in turn and stays for the next: on PoCL 3.1 a process's first compile costs about
// 0.8 s more than the next one on a 2-core Zen 1 (the driver's own start-up), which a helper
// per job paid every time. Context::start_background_builder has the helper pay it ahead.
//
// CLSHADE_BUILDER chooses: unset or empty, the helper installed with the library; a path, that
// helper; "thread", always a thread; "wait", no background builds at all (WhenReady then builds
// in the calling thread, as Always does: for tests and batch jobs that want each call's kernel
// fixed).
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "context_impl.hpp"
#include "plan.hpp"

namespace clshade {

enum class BuildMode { Process, Thread, Wait };

// A running clshade-builder, shared by every Context of this process that starts background
// builds with the same helper, device and environment (background.cpp).
struct HelperProcess;

struct BuilderSetting {
  BuildMode mode = BuildMode::Process;
  std::string helper;  // Process: the executable ("" when none is found)
  // CLSHADE_BUILDER_NICE, 0 to 19: the nice value of the helper's session, where Linux groups
  // processes by session for scheduling (autogroup). 0 lets the helper take one core's share
  // beside the caller's frames, so the specialised kernel comes soonest; 19 leaves the frames
  // nearly all the machine, and the specialised kernel comes later (docs/PERFORMANCE.md).
  int session_nice = 0;
  bool session_nice_given = false;  // CLSHADE_BUILDER_NICE held one of those values
};
// The helper's session nice where Context::start_background_builder starts it and
// CLSHADE_BUILDER_NICE is not set. Such a helper has paid the driver's start-up before any job,
// so a build needs less time, and an application that starts it ahead shades frames as it
// builds. Measured with clshade-bench --specialisation on a 2-core AMD EPYC (Zen 1), helper
// started ahead (docs/PERFORMANCE.md): at 0, frames beside the build took 1.75 to 2.68x the
// frames after it (medians per family), the specialised kernel in use after 1.02 to 1.28 s; at 5,
// 0.96 to 1.66x and 1.24 to 1.65 s.
constexpr int kStartedAheadSessionNice = 5;
// How long each of the helper's builds runs at nice 19 before its session takes that nice value
// (host/lib/build_priority.hpp), where the driver's start-up is behind the helper. A build that
// fits in the frames' idle time then costs them next to nothing, and one that does not is
// raised in time for the specialised kernel to be in use within about 2 s. Measured with
// clshade-bench --specialisation on a 2-core AMD EPYC (Zen 3), helper started ahead, four
// alternating rounds (docs/PERFORMANCE.md): without the ramp, frames beside the build at
// medians 1.06 to 1.92x an idle frame (11 of 20 over 1.5x), in use after 0.52 to 0.84 s; with
// it, 1.00 to 1.88x (2 of 20) and 0.57 to 1.30 s.
constexpr int kBuildRaiseAfterMs = 800;
// From CLSHADE_BUILDER and CLSHADE_BUILDER_NICE, read at each call (builder_setting.cpp).
BuilderSetting builder_setting();
// Whether `path` names a file this process may execute.
bool is_executable(const std::string& path);

// One program to build in the background, with what its first launch needs.
struct BuildJob {
  std::string entry, options;
  Plan plan;
  // Built in this process already: only a helper's copy for the disk cache is wanted (a
  // thread's would compile again for nothing), so the job is dropped when no helper can run.
  bool store_only = false;
};

class BackgroundBuilds {
 public:
  explicit BackgroundBuilds(Context::Impl& ctx);
  ~BackgroundBuilds();  // waits for build threads; helper processes finish on their own
  BackgroundBuilds(const BackgroundBuilds&) = delete;
  BackgroundBuilds& operator=(const BackgroundBuilds&) = delete;

  // Queues `job` unless it is queued, building or done already; never waits for a compile. One
  // job builds at a time. The caller holds the Context's mutex, as for every call below.
  void request(const BuildJob& job);
  // Whether the program of `key` is queued or building.
  bool pending(const std::string& key);
  // The finished program of `key`, now in the Context's table with its kernel launched once;
  // null while it builds, if it was never asked for, or when it failed.
  ProgramEntry* take(const std::string& key);
  // Waits until no job is queued or building, for tools and tests; false after `seconds`.
  bool wait_idle(double seconds);

 private:
  enum class State { Queued, Building, Done, Failed, Taken };
  struct Job {
    BuildJob build;
    State state = State::Queued;
    bool by_process = false;
    std::shared_ptr<HelperProcess> helper;  // the helper building it, when by_process
    unsigned id = 0;                        // the job's number with that helper
    bool resent = false;                    // sent again after a helper that had gone idle
    std::string said;                       // what the helper has reported so far
    bool in_driver_cache = false;  // done at "launched": the driver's cache holds the program
    bool source_counted = false;   // the helper's "source ..." line is in the counters
    // A thread's result, under done_mutex_.
    std::optional<ProgramEntry> built;
    std::string error;
  };

  void pump();              // finishes what has finished and starts the next job
  void hand_over_queued();  // at the end: what is queued goes to the helper, if one can run
  void start(const std::string& key, Job& job);
  bool start_process(const std::string& key, Job& job, const BuilderSetting& setting);
  // What a thread does for a job: build it, or take over the program a helper has built.
  enum class Take { Build, HelpersProgram };
  void start_thread(const std::string& key, Job& job, Take take);
  void check_process(Job& job);

  Context::Impl& ctx_;
  std::map<std::string, Job> jobs_;
  std::vector<std::string> queue_;  // keys, oldest first
  std::string building_;            // the key being built, if any
  std::mutex done_mutex_;           // guards Job::state, built and error for thread jobs
  std::vector<std::thread> threads_;
};

// The Context's background builds, created at first use. The caller holds the Context's mutex.
BackgroundBuilds& background_builds(Context::Impl& ctx);

}  // namespace clshade
