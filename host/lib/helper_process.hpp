// The clshade-builder helper that a process's background builds go to (background.hpp), and
// the socket its jobs and reports travel on (host/builder/main.cpp gives the protocol). The
// Contexts of a process share one helper per executable, device and environment.
#pragma once

#include <sys/types.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "clshade/context.hpp"

namespace clshade {

// One running helper and this process's end of its socket. Every member under `mutex`:
// Contexts on different threads share it.
struct HelperProcess {
  std::mutex mutex;
  int fd = -1;
  pid_t launcher = -1;  // the --detach launcher, which exits at once; reaped when it has
  bool ended = false;   // the helper has closed its end: exited, or gone idle
  unsigned next_id = 1;
  std::string inbox;                     // what came after the last complete line
  std::map<unsigned, std::string> said;  // the lines of each job still listened to
  unsigned warm_id = 0;                  // the start-up request sent (start_helper_ahead), if any
  bool warm = false;                     // the helper has reported its start-up done

  HelperProcess() = default;
  HelperProcess(const HelperProcess&) = delete;
  HelperProcess& operator=(const HelperProcess&) = delete;
  ~HelperProcess();  // the helper sees the socket close, finishes its jobs and exits

  // Reads whatever has arrived, without waiting, into the jobs' lines.
  void collect();
  // Sends one line; false when the helper has gone.
  bool send(const std::string& line);
};

// The running helper `helper` for this device and this process's environment, or a new one
// started with `session_nice` (BuilderSetting); null when none can start.
std::shared_ptr<HelperProcess> helper_for(const std::string& helper, const DeviceInfo& info,
                                          int session_nice);

// Context::start_background_builder: starts the helper that CLSHADE_BUILDER names for this
// device, unless it runs already, and asks it to open the device and make the driver's first
// compile of the process now, then to stay while this process lives. Waits up to
// `wait_seconds` for it to say so; whether it has. False at once where background builds do not
// go to a helper (BuildMode::Thread or Wait, no helper installed, no disk cache).
bool start_helper_ahead(const DeviceInfo& info, double wait_seconds);

}  // namespace clshade
