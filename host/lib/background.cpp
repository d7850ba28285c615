#include "background.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>

#include "clshade/errors.hpp"
#include "disk_cache.hpp"
#include "dispatch.hpp"
#include "helper_process.hpp"
#include "program_cache.hpp"

namespace clshade {

Context::Impl::Impl() = default;
Context::Impl::~Impl() = default;

BackgroundBuilds& background_builds(Context::Impl& ctx) {
  if (!ctx.builds) ctx.builds = std::make_unique<BackgroundBuilds>(ctx);
  return *ctx.builds;
}

BackgroundBuilds::BackgroundBuilds(Context::Impl& ctx) : ctx_(ctx) {}

BackgroundBuilds::~BackgroundBuilds() {
  hand_over_queued();
  for (std::thread& t : threads_) t.join();
  // A helper finishes what it was sent for this Context; nobody here listens any more.
  for (auto& kv : jobs_) {
    if (!kv.second.helper) continue;
    std::lock_guard<std::mutex> lock(kv.second.helper->mutex);
    kv.second.helper->said.erase(kv.second.id);
  }
}

// Jobs wait here while the helper builds the one before. A caller that goes before they leave
// (a one-shot `clshade render` exits within milliseconds of its first call) sends them now: the
// helper builds them after the caller has gone, as it does the job it has. Without this, the
// programs such a caller built itself, which it asks the helper to store, never reached the
// disk cache, and every later run built them again (a render of a new feature set then took
// about 50 ms where it takes about 20). Only what a helper can take: no thread starts here.
void BackgroundBuilds::hand_over_queued() {
  const BuilderSetting setting = builder_setting();
  if (setting.mode != BuildMode::Process || disk_cache::directory().empty()) return;
  for (const std::string& key : queue_) {
    Job& job = jobs_.at(key);
    if (!job.by_process && job.error.empty()) start_process(key, job, setting);
  }
  queue_.clear();
}

void BackgroundBuilds::request(const BuildJob& job) {
  const std::string key = program_key(ctx_, job.entry, job.options);
  if (jobs_.count(key)) return;
  Job& j = jobs_[key];
  j.build = job;
  queue_.push_back(key);
  pump();
}

bool BackgroundBuilds::pending(const std::string& key) {
  pump();
  auto it = jobs_.find(key);
  if (it == jobs_.end()) return false;
  std::lock_guard<std::mutex> lock(done_mutex_);
  return it->second.state == State::Queued || it->second.state == State::Building;
}

ProgramEntry* BackgroundBuilds::take(const std::string& key) {
  pump();
  auto it = jobs_.find(key);
  if (it == jobs_.end()) return nullptr;
  Job& job = it->second;
  State state;
  {
    std::lock_guard<std::mutex> lock(done_mutex_);
    state = job.state;
  }
  if (state != State::Done) return nullptr;
  // Built, or loaded after the helper built it, and launched once, by a thread (start_thread):
  // the calling thread only moves it into the table.
  std::lock_guard<std::mutex> lock(done_mutex_);
  ProgramEntry* entry = &ctx_.programs.insert_or_assign(key, std::move(*job.built)).first->second;
  job.built.reset();
  job.state = State::Taken;
  return entry;
}

bool BackgroundBuilds::wait_idle(double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    pump();
    bool busy = !queue_.empty() || !building_.empty();
    if (!busy) return true;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void BackgroundBuilds::pump() {
  if (!building_.empty()) {
    Job& job = jobs_.at(building_);
    if (job.by_process) check_process(job);
    std::lock_guard<std::mutex> lock(done_mutex_);
    if (job.state == State::Building) return;
    building_.clear();
  }
  while (!queue_.empty() && building_.empty()) {
    const std::string key = queue_.front();
    queue_.erase(queue_.begin());
    start(key, jobs_.at(key));
  }
}

void BackgroundBuilds::start(const std::string& key, Job& job) {
  const BuilderSetting setting = builder_setting();
  building_ = key;
  {
    std::lock_guard<std::mutex> lock(done_mutex_);
    job.state = State::Building;
  }
  // The helper hands its program over through the disk cache, so it needs one.
  const bool process = setting.mode == BuildMode::Process && !job.by_process && job.error.empty() &&
                       !disk_cache::directory().empty();
  if (process && start_process(key, job, setting)) return;
  if (job.build.store_only) {
    std::lock_guard<std::mutex> lock(done_mutex_);
    job.state = State::Failed;
    return;
  }
  start_thread(key, job, Take::Build);
}

bool BackgroundBuilds::start_process(const std::string& key, Job& job,
                                     const BuilderSetting& setting) {
  (void)key;
  const std::string& helper = setting.helper;
  if (!is_executable(helper)) return false;
  const Plan& plan = job.build.plan;
  if (job.build.entry.find_first_of("\t\n") != std::string::npos ||
      job.build.options.find_first_of("\t\n") != std::string::npos)
    return false;  // not expressible in the protocol's lines; never the case for clshade's own
  // A helper that has gone idle is found out by the send; the second try starts a new one.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const std::shared_ptr<HelperProcess> h = helper_for(helper, ctx_.info, setting.session_nice);
    if (!h) return false;
    std::lock_guard<std::mutex> lock(h->mutex);
    const unsigned id = h->next_id++;
    const std::string line =
        std::to_string(id) + '\t' + job.build.entry + '\t' + job.build.options + '\t' +
        std::to_string(static_cast<int>(plan.config.precision)) + '\t' +
        std::to_string(plan.config.lanes) + '\t' + std::to_string(plan.local_size) + '\n';
    h->said[id];  // listened to from now on
    if (h->send(line)) {
      job.by_process = true;
      job.helper = h;
      job.id = id;
      job.said.clear();
      job.source_counted = false;
      return true;
    }
    h->said.erase(id);
  }
  return false;
}

// PoCL keeps every program it builds, and every work-group function it compiles, in its own
// cache (unless POCL_KERNEL_CACHE=0): a program the helper has launched is then a build of tens
// of milliseconds here, well before the helper has written clshade's entry.
bool driver_caches_builds(const DeviceInfo& info) {
  const char* off = std::getenv("POCL_KERNEL_CACHE");
  return info.platform_name.find("Portable Computing Language") != std::string::npos &&
         !(off && std::strcmp(off, "0") == 0);
}

void BackgroundBuilds::check_process(Job& job) {
  HelperProcess& helper = *job.helper;
  bool ended;
  {
    std::lock_guard<std::mutex> lock(helper.mutex);
    helper.collect();
    auto it = helper.said.find(job.id);
    if (it != helper.said.end()) job.said = it->second;
    ended = helper.ended;
  }
  if (!job.source_counted) {
    // The helper names its program's origin before it launches the kernel.
    if (job.said.find("source built\n") != std::string::npos) {
      disk_cache::count(disk_cache::Event::HelperBuild);
      job.source_counted = true;
    } else if (job.said.find("source cache\n") != std::string::npos) {
      disk_cache::count(disk_cache::Event::HelperLoad);
      job.source_counted = true;
    }
  }
  const bool stored = job.said.find("ok\n") != std::string::npos;
  const bool launched = job.said.find("launched\n") != std::string::npos;
  const bool failed = job.said.find("failed: ") != std::string::npos;
  const bool ready = stored || (launched && driver_caches_builds(ctx_.info));
  {
    std::lock_guard<std::mutex> lock(done_mutex_);
    if (ready) {
      job.in_driver_cache = !stored;
      // A copy for the disk cache of what this process holds: nothing to take over.
      if (job.build.store_only) job.state = State::Done;
    } else if (!ended && !failed) {
      return;  // still building
    } else if (!failed && job.said.empty() && !job.resent) {
      // The helper went idle as the job was sent, before it read it: once more, to a new one.
      job.resent = true;
      job.by_process = false;
      job.state = State::Queued;
      queue_.insert(queue_.begin(), building_);
    } else if (job.build.store_only) {
      job.state = State::Failed;
    } else {
      // Tried again on a thread.
      job.error = job.said.empty() ? "the helper exited" : job.said;
      job.by_process = false;
      job.state = State::Queued;
      queue_.insert(queue_.begin(), building_);
    }
  }
  // The helper goes on storing the program, if it has not yet; nobody needs to hear about it.
  {
    std::lock_guard<std::mutex> lock(helper.mutex);
    helper.said.erase(job.id);
  }
  job.helper.reset();
  if (ready && !job.build.store_only) start_thread(building_, job, Take::HelpersProgram);
}

void BackgroundBuilds::start_thread(const std::string& key, Job& job, Take take) {
  job.by_process = false;
  // The thread reads the Context's OpenCL objects, which OpenCL lets threads share, and its
  // own queue; it writes only the job, under done_mutex_.
  const bool from_disk = take == Take::HelpersProgram && !job.in_driver_cache;
  threads_.emplace_back([this, key, &job, take, from_disk] {
    std::optional<ProgramEntry> built;
    std::string error;
    try {
      ProgramEntry e;
      e.key = key;
      e.kernel_name = job.build.entry.substr(0, job.build.entry.rfind('.'));
      // The helper's program: from clshade's cache where the helper has stored it, else built
      // again, which the driver's own cache makes tens of milliseconds (a compile where the
      // helper's program did not reach this process: another library version, say). Either
      // way on this thread, not in the call that first uses it: measured with clshade-bench
      // --specialisation on PoCL 3.1, AVX2 (AMD EPYC, Zen 3), the build took 36 to 66 ms of
      // that call, whose frame took 3 to 17 ms otherwise.
      std::optional<cl::Program> loaded;
      if (from_disk) loaded = load_program(ctx_, job.build.entry, job.build.options);
      e.program =
          loaded ? std::move(*loaded)
                 : build_program(ctx_.context, ctx_.device, job.build.entry, job.build.options);
      cl::CommandQueue queue = cl_call([&] { return cl::CommandQueue(ctx_.context, ctx_.device); });
      first_launch(ctx_, e, job.build.plan, &queue);
      // The helper stores what it built; a compile of this process's own is stored from here.
      e.built_here =
          !disk_cache::directory().empty() && (take == Take::Build || (from_disk && !loaded));
      built = std::move(e);
    } catch (const std::exception& ex) {
      error = ex.what();
    }
    std::lock_guard<std::mutex> lock(done_mutex_);
    job.built = std::move(built);
    job.error = error;
    job.state = job.built ? State::Done : State::Failed;
  });
}

}  // namespace clshade
