// clshade-builder: builds programs for a process that shades meanwhile (host/lib/background.hpp)
// and stores them in the on-disk program cache, each with its kernel's work-group function
// compiled by a first launch, so that the process loads them in milliseconds. Run by the
// library, not by users. It serves the jobs its caller sends on descriptor 3, a socket, one per
// line:
//   <id> TAB <entry> TAB <options> TAB <precision> TAB <lanes> TAB <local size> NEWLINE
// one after the other, and reports on the same socket, each line starting with the job's id and
// a space: "source built" or "source cache" (found in the cache, stored by another process),
// "launched" once the driver has compiled the kernel (PoCL keeps it in its own cache then,
// where the caller can find it at once), then "ok" once the program is in clshade's cache, or
// "failed: why". One helper serves every feature set its caller meets, so that only the first
// pays the driver's start-up (on PoCL 3.1 a one-line kernel's first build in a process took
// 1.1 s on a 2-core Zen 1, the next 0.32 s). A line "<id> TAB warm" (Context::
// start_background_builder) asks for that start-up now, ahead of any job; the helper answers
// "warm" and stays from then on until its caller has gone. It exits once the caller has closed
// its end and the jobs it has are done, or after --idle-seconds (default 60) without a job.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "build_priority.hpp"
#include "clshade/context.hpp"
#include "clshade/errors.hpp"
#include "context_impl.hpp"
#include "disk_cache.hpp"
#include "dispatch.hpp"
#include "plan.hpp"
#include "program_cache.hpp"

namespace {

void report(int fd, const std::string& line) {
  const std::string s = line + "\n";
  // MSG_NOSIGNAL: a caller that has gone must not end the build of what it asked for.
  ssize_t ignored = ::send(fd, s.data(), s.size(), MSG_NOSIGNAL);
  (void)ignored;
}

// One build of a program at a time on this machine: every process that shades a new feature set
// starts a helper for it, and a dozen processes doing so at once would otherwise compile the
// same program a dozen times over, on the cores their frames need. The helper holds an exclusive
// lock on a file next to the program's cache entry while it builds; another helper for the same
// program sleeps on that lock, then finds the program in the cache and loads it in milliseconds.
// The kernel drops the lock when its holder exits, however it exits, so a crashed build leaves
// no stale lock. A build without the lock (no cache directory, a file that cannot be created) is
// only slower, never wrong.
class BuildLock {
 public:
  // `what`: everything that names the build (device, entry, options). A helper's first job
  // takes it before OpenCL opens, so that a helper waiting on another's build holds no driver
  // memory; later jobs find OpenCL open already.
  explicit BuildLock(const std::string& what) {
    const std::string dir = clshade::disk_cache::directory();
    if (dir.empty()) return;
    path_ =
        dir + "/" + clshade::disk_cache::hex64(clshade::disk_cache::fnv1a64(what)) + ".building";
    for (;;) {
      const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0) return;
      if (::flock(fd, LOCK_EX) != 0) {
        ::close(fd);
        if (errno == EINTR) continue;
        return;
      }
      // The holder before us removes the file when it is done: locked, ours is the file at the
      // path only if nobody removed it meanwhile; otherwise lock the new one.
      struct stat held {
      }, named{};
      if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
        fd_ = fd;
        return;
      }
      ::close(fd);
    }
  }
  ~BuildLock() {
    if (fd_ < 0) return;
    ::unlink(path_.c_str());  // before the unlock: a waiter then sees another file and retries
    ::close(fd_);
  }
  BuildLock(const BuildLock&) = delete;
  BuildLock& operator=(const BuildLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// One job of the caller's, as it sent it.
struct Job {
  std::string id, entry, options, precision, lanes, local_size;
};

// A start-up request: "<id> TAB warm".
bool parse_warm(const std::string& line, std::string& id) {
  const std::size_t tab = line.find('\t');
  if (tab == std::string::npos || line.compare(tab + 1, std::string::npos, "warm") != 0)
    return false;
  id = line.substr(0, tab);
  return true;
}

bool parse_job(const std::string& line, Job& j) {
  std::vector<std::string> f;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find('\t', b);
    f.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  if (f.size() != 6) return false;
  j = Job{f[0], f[1], f[2], f[3], f[4], f[5]};
  return true;
}

class Server {
 public:
  // grace_ms >= 0: each build after the driver's start-up runs at nice 19 for that long, then at
  // raised_nice (build_priority.hpp); the session's own, which this helper has to itself.
  Server(std::string device, std::string device_name, int fd, int raised_nice, int grace_ms)
      : device_(std::move(device)),
        device_name_(std::move(device_name)),
        fd_(fd),
        raised_nice_(raised_nice),
        grace_ms_(grace_ms) {}

  void run(const Job& j) {
    using namespace clshade;
    try {
      // Everything that names the build, as every helper version spells it for the lock.
      const std::string what = "device=" + device_ + "\ndevice-name=" + device_name_ +
                               "\nentry=" + j.entry + "\nlanes=" + j.lanes +
                               "\nlocal-size=" + j.local_size + "\noptions=" + j.options +
                               "\nprecision=" + j.precision + "\n";
      const BuildLock lock(what);
      // Not for a first build that carries the driver's start-up (about a second on PoCL): at
      // the lowest priority it would keep the specialised kernel waiting past its time.
      std::optional<BuildPriority> priority;
      if (grace_ms_ >= 0 && compiled_)
        priority.emplace(raised_nice_, std::chrono::milliseconds(grace_ms_));
      Context::Impl& ctx = context();
      Plan plan;
      plan.config.precision = static_cast<Precision>(std::stoi(j.precision));
      plan.config.lanes = static_cast<unsigned>(std::stoul(j.lanes));
      plan.local_size = std::stoul(j.local_size);
      ProgramOrigin origin;
      ProgramEntry& entry = get_program(ctx, j.entry, j.options, nullptr, &origin);
      say(j, origin == ProgramOrigin::Built ? "source built" : "source cache");
      first_launch(ctx, entry, plan);
      say(j, "launched");
      // Already in the cache (another process stored it meanwhile): nothing to store.
      if (origin == ProgramOrigin::Built && !store_program(ctx, entry))
        throw Error("the program could not be stored in the program cache");
      say(j, "ok");
    } catch (const std::exception& e) {
      say(j, std::string("failed: ") + e.what());
    }
    compiled_ = true;  // or tried to: the driver's start-up is behind this process either way
  }

  // The start-up that the first job would pay otherwise: the device opened, and the driver's
  // first compile of the process, of a one-line kernel that nothing keeps, then a launch. It
  // must miss the driver's cache to do any good (a kernel PoCL finds in its cache loads what a
  // compile needs later, its kernel library among them: measured on PoCL 3.1, the next new
  // program's build took 1.1 s after a cached one-line kernel, 0.32 s after a compiled one),
  // so its source is new each time, and its entry is removed from PoCL's cache after. Where a
  // job is waiting already, or one was built before, that job makes the compile, and only the
  // device is opened.
  void warm(const std::string& id, bool job_waiting) {
    try {
      clshade::Context::Impl& ctx = context();
      if (!job_waiting && !compiled_) {
        compiled_ = true;
        {
          const std::string name = kWarmKernel + std::to_string(::getpid());
          const std::string nonce =
              std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
          cl::Program p(ctx.context,
                        "kernel void " + name + "(global ulong* a) { a[0] = " + nonce + "ul; }");
          p.build(std::vector<cl::Device>{ctx.device});
          cl::Kernel k(p, name.c_str());
          cl::Buffer b(ctx.context, CL_MEM_WRITE_ONLY, sizeof(cl_ulong));
          k.setArg(0, b);
          cl::CommandQueue q(ctx.context, ctx.device);
          q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(1), cl::NDRange(1));
          q.finish();
        }
        if (ctx.info.platform_name.find("Portable Computing Language") != std::string::npos)
          forget_warm_programs();
      }
      say(id, "warm");
    } catch (const std::exception& e) {
      say(id, std::string("failed: ") + e.what());
    }
  }

 private:
  // The warm-up kernel's name, followed by the helper's process id.
  static constexpr const char* kWarmKernel = "clshade_builder_warm_up_";

  // Removes from PoCL's cache this helper's warm-up program, and those that other helpers left
  // more than ten minutes ago (killed before they could remove theirs); not the warm-up another
  // helper may be building now. PoCL 3.1 keeps a program in <cache>/<2 letters>/<rest of its
  // hash>/, with a folder per kernel in it. The cache is where PoCL puts it (its
  // lib/CL/pocl_cache.c): POCL_CACHE_DIR, else $XDG_CACHE_HOME/pocl/kcache, else
  // $HOME/.cache/pocl/kcache; with POCL_KERNEL_CACHE=0 PoCL removes its programs itself.
  static void forget_warm_programs() {
    namespace fs = std::filesystem;
    const char* off = std::getenv("POCL_KERNEL_CACHE");
    if (off && std::strcmp(off, "0") == 0) return;
    fs::path top;
    const char* dir = std::getenv("POCL_CACHE_DIR");
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    if (dir)
      top = dir;
    else if (xdg && *xdg)
      top = fs::path(xdg) / "pocl/kcache";
    else if (home)
      top = fs::path(home) / ".cache/pocl/kcache";
    else
      top = "/tmp/pocl/kcache";
    const std::string mine = kWarmKernel + std::to_string(::getpid());
    const auto stale = fs::file_time_type::clock::now() - std::chrono::minutes(10);
    std::error_code ec;
    for (fs::directory_iterator a(top, ec), end; !ec && a != end; a.increment(ec)) {
      if (a->path().filename().string().size() != 2) continue;
      std::error_code ec2;
      for (fs::directory_iterator b(a->path(), ec2); !ec2 && b != end; b.increment(ec2)) {
        std::error_code ec3;
        for (fs::directory_iterator k(b->path(), ec3); !ec3 && k != end; k.increment(ec3)) {
          const std::string name = k->path().filename().string();
          if (name.rfind(kWarmKernel, 0) != 0) continue;
          std::error_code ec4;
          const auto when = fs::last_write_time(k->path(), ec4);
          if (name == mine || (!ec4 && when < stale)) fs::remove_all(b->path(), ec4);
          break;  // a warm-up program has one kernel; the folder is gone or stays
        }
      }
    }
  }

  // Opened at the first job, after its lock: a helper waiting on another's build holds no
  // driver memory yet.
  clshade::Context::Impl& context() {
    using namespace clshade;
    if (!context_) {
      context_ = std::make_unique<Context>(device_);
      if (context_impl(*context_).info.device_name != device_name_) {
        const std::string found = context_impl(*context_).info.device_name;
        context_.reset();
        throw DeviceError("device " + device_ + " is " + found + ", not " + device_name_);
      }
    }
    return context_impl(*context_);
  }
  void say(const Job& j, const std::string& what) { say(j.id, what); }
  void say(const std::string& id, const std::string& what) { report(fd_, id + " " + what); }

  std::string device_, device_name_;
  int fd_;
  int raised_nice_, grace_ms_;
  bool compiled_ = false;  // the driver has compiled for this process: its start-up is paid
  std::unique_ptr<clshade::Context> context_;
};

// The jobs, as they come, until the caller is gone and they are done, or until it has been
// quiet for idle_ms.
int serve(Server& server, int fd, int idle_ms) {
  std::string inbox;
  std::deque<std::string> lines;
  bool open = true;
  for (;;) {
    while (lines.empty() && open) {
      pollfd p{fd, POLLIN, 0};
      const int r = ::poll(&p, 1, idle_ms);
      if (r == 0) return 0;
      if (r < 0) {
        if (errno == EINTR) continue;
        return 1;
      }
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {
        open = false;
        break;
      }
      inbox.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = inbox.find('\n')) != std::string::npos;) {
        lines.push_back(inbox.substr(0, nl));
        inbox.erase(0, nl + 1);
      }
    }
    if (lines.empty()) return 0;
    const std::string line = lines.front();
    lines.pop_front();
    Job job;
    std::string warm_id;
    if (parse_warm(line, warm_id)) {
      idle_ms = -1;  // asked to be ready for what comes: no idle end while the caller lives
      server.warm(warm_id, !lines.empty());
    } else if (parse_job(line, job)) {
      server.run(job);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> a;
  bool detach = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--detach") {
      detach = true;
    } else if (arg.rfind("--", 0) == 0 && i + 1 < argc) {
      a[arg.substr(2)] = argv[++i];
    } else {
      std::cerr << "clshade-builder: unexpected argument '" << arg << "'\n";
      return 2;
    }
  }
  for (const char* k : {"device", "device-name"}) {
    if (!a.count(k)) {
      std::cerr << "clshade-builder: --" << k << " is required (the library runs this tool)\n";
      return 2;
    }
  }
  const int idle_ms = 1000 * (a.count("idle-seconds") ? std::atoi(a["idle-seconds"].c_str()) : 60);
  if (detach) {
    // The caller reaps this process at once; the builds go on in a child of init, so that the
    // caller never has to wait for them, even when it exits first.
    const pid_t pid = ::fork();
    if (pid < 0) return 1;
    if (pid > 0) return 0;
    ::setsid();
  }
  ::signal(SIGPIPE, SIG_IGN);
  // Where the kernel groups processes by session for scheduling (Linux's autogroup), the session
  // started above competes with the caller's as an equal, and the build takes about one core's
  // share while frames are shaded; --session-nice (the library's CLSHADE_BUILDER_NICE) lowers
  // the session's weight. Measured with clshade-bench --specialisation on a 2-core AMD EPYC:
  // at 0 (the default) frames beside the build took 1.42 to 2.83x the generic frames shaded
  // after it (medians of seven runs' families), and the specialised kernel was in use after
  // 0.78 to 1.75 s; at 19, 0.84 to 1.70x and 3.2 to 8.8 s (docs/PERFORMANCE.md). With
  // --raise-after-ms each build starts at 19 and takes the session's nice only after that long
  // (build_priority.hpp). Within the session, nice(10) below.
  int session_nice = 0, grace_ms = -1;
  if (detach && a.count("session-nice")) {  // a session of its own: see --detach above
    const int n = std::atoi(a["session-nice"].c_str());
    if (n >= 0 && n <= 19) {
      session_nice = n;
      // Only where the kernel has autogroups; a failed change leaves the default.
      // Linux allows one change per 100 ms on the whole machine: another helper's may be recent.
      const clshade::NiceChange c =
          n > 0 ? clshade::set_session_nice_retrying(n, 20) : clshade::NiceChange::Done;
      if (c != clshade::NiceChange::Unsupported && a.count("raise-after-ms"))
        grace_ms = std::max(0, std::atoi(a["raise-after-ms"].c_str()));
    }
  }
  if (::nice(10) == -1) {
  }
  Server server(a["device"], a["device-name"], 3, session_nice, grace_ms);
  return serve(server, 3, idle_ms);
}
