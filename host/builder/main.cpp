// clshade-builder: builds one program for a process that shades meanwhile (host/lib/background.hpp)
// and stores it in the on-disk program cache, with its kernel's work-group function compiled by
// a first launch, so that the process loads it in milliseconds. Run by the library, not by
// users: it reports on the file descriptor it is given "source built" or "source cache" (found
// in the cache, stored by another process), "launched" once the driver has compiled
// the kernel (PoCL keeps it in its own cache then, where the caller can find it at once), then
// "ok" once the program is in clshade's cache, or "failed: why".
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <string>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"
#include "context_impl.hpp"
#include "disk_cache.hpp"
#include "dispatch.hpp"
#include "plan.hpp"
#include "program_cache.hpp"

namespace {

void report(int fd, const std::string& line) {
  if (fd < 0) return;
  const std::string s = line + "\n";
  ssize_t ignored = ::write(fd, s.data(), s.size());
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
  // `what`: everything that names the build (device, entry, options); taken before OpenCL
  // opens, so that a waiting helper holds no driver memory.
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

int run(const std::map<std::string, std::string>& a, int notify_fd) {
  using namespace clshade;
  try {
    std::string what;
    for (const auto& kv : a)
      if (kv.first != "notify-fd") what += kv.first + '=' + kv.second + '\n';
    const BuildLock lock(what);
    Context context(a.at("device"));
    Context::Impl& ctx = context_impl(context);
    if (ctx.info.device_name != a.at("device-name"))
      throw DeviceError("device " + a.at("device") + " is " + ctx.info.device_name + ", not " +
                        a.at("device-name"));
    Plan plan;
    plan.config.precision = static_cast<Precision>(std::stoi(a.at("precision")));
    plan.config.lanes = static_cast<unsigned>(std::stoul(a.at("lanes")));
    plan.local_size = std::stoul(a.at("local-size"));
    ProgramOrigin origin;
    ProgramEntry& entry = get_program(ctx, a.at("entry"), a.at("options"), nullptr, &origin);
    report(notify_fd, origin == ProgramOrigin::Built ? "source built" : "source cache");
    first_launch(ctx, entry, plan);
    report(notify_fd, "launched");
    // Already in the cache (another process stored it meanwhile): nothing to store.
    if (origin == ProgramOrigin::Built && !store_program(ctx, entry))
      throw Error("the program could not be stored in the program cache");
    report(notify_fd, "ok");
    return 0;
  } catch (const std::exception& e) {
    report(notify_fd, std::string("failed: ") + e.what());
    return 1;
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
  for (const char* k :
       {"device", "device-name", "entry", "options", "precision", "lanes", "local-size"}) {
    if (!a.count(k)) {
      std::cerr << "clshade-builder: --" << k << " is required (the library runs this tool)\n";
      return 2;
    }
  }
  const int notify_fd = a.count("notify-fd") ? std::atoi(a["notify-fd"].c_str()) : -1;
  if (detach) {
    // The caller reaps this process at once; the build goes on in a child of init, so that the
    // caller never has to wait for it, even when it exits first.
    const pid_t pid = ::fork();
    if (pid < 0) return 1;
    if (pid > 0) return 0;
    ::setsid();
  }
  // The caller may stop listening once the kernel is launched; the store goes on regardless.
  ::signal(SIGPIPE, SIG_IGN);
  // Below the caller's priority: the build should take idle cores, not the shading's.
  if (::nice(10) == -1) {
  }
  return run(a, notify_fd);
}
