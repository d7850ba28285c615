// clshade-builder: builds one program for a process that shades meanwhile (host/lib/background.hpp)
// and stores it in the on-disk program cache, with its kernel's work-group function compiled by
// a first launch, so that the process loads it in milliseconds. Run by the library, not by
// users: it reports on the file descriptor it is given, "launched" once the driver has compiled
// the kernel (PoCL keeps it in its own cache then, where the caller can find it at once), then
// "ok" once the program is in clshade's cache, or "failed: why".
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <string>

#include "clshade/context.hpp"
#include "clshade/errors.hpp"
#include "context_impl.hpp"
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

int run(const std::map<std::string, std::string>& a, int notify_fd) {
  using namespace clshade;
  try {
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
