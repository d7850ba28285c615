#include "helper_process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <thread>
#include <vector>

#include "background.hpp"
#include "disk_cache.hpp"

extern char** environ;

namespace clshade {

HelperProcess::~HelperProcess() {
  if (fd >= 0) ::close(fd);
  if (launcher > 0) ::waitpid(launcher, nullptr, WNOHANG);
}

void HelperProcess::collect() {
  if (launcher > 0 && ::waitpid(launcher, nullptr, WNOHANG) == launcher) launcher = -1;
  char buf[4096];
  while (!ended) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      inbox.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) ended = true;
      break;
    }
  }
  for (std::size_t nl; (nl = inbox.find('\n')) != std::string::npos;) {
    const std::string line = inbox.substr(0, nl);
    inbox.erase(0, nl + 1);
    const std::size_t space = line.find(' ');
    if (space == std::string::npos) continue;
    auto it = said.find(static_cast<unsigned>(std::strtoul(line.c_str(), nullptr, 10)));
    if (it != said.end()) it->second += line.substr(space + 1) + "\n";
  }
}

bool HelperProcess::send(const std::string& line) {
  std::size_t done = 0;
  while (!ended && done < line.size()) {
    // MSG_NOSIGNAL: a helper that has exited must not end this process with SIGPIPE.
    const ssize_t n = ::send(fd, line.data() + done, line.size() - done, MSG_NOSIGNAL);
    if (n > 0)
      done += static_cast<std::size_t>(n);
    else if (n < 0 && errno == EINTR)
      continue;
    else
      ended = true;
  }
  return !ended;
}

namespace {

// What a helper inherits and builds with, besides its device: the executable and the
// environment that chooses caches and driver settings. A Context that finds another helper
// running for the same identity sends it its jobs.
std::string helper_identity(const std::string& helper, const DeviceInfo& info) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string v = *e;
    for (const char* prefix : {"CLSHADE_", "POCL_", "OCL_ICD", "XDG_CACHE_HOME=", "HOME=", "LD_"})
      if (v.rfind(prefix, 0) == 0) env.push_back(v);
  }
  std::sort(env.begin(), env.end());
  std::string id = helper + '\n' + std::to_string(info.platform_index) + ':' +
                   std::to_string(info.device_index) + '\n' + info.device_name + '\n';
  for (const std::string& v : env) id += v + '\n';
  return id;
}

std::shared_ptr<HelperProcess> spawn_helper(const std::string& helper, const DeviceInfo& info,
                                            int session_nice) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return nullptr;
  const std::vector<std::string> args = {
      helper,
      "--device",
      std::to_string(info.platform_index) + ":" + std::to_string(info.device_index),
      "--device-name",
      info.device_name,
      "--for-pid",  // for people and tests looking at processes; the helper ignores it
      std::to_string(::getpid()),
      "--session-nice",
      std::to_string(session_nice),
      "--raise-after-ms",
      std::to_string(kBuildRaiseAfterMs),
      "--detach"};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The helper's end becomes its fd 3 (dup2 clears close-on-exec on the copy). Its standard
  // streams are /dev/null: the helper outlives a one-shot caller, and a pipe it held open (a
  // shell's `| tail`, a test harness reading the caller's output) would wait for it.
  posix_spawn_file_actions_adddup2(&actions, fds[1], 3);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, helper.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (err != 0) {
    ::close(fds[0]);
    return nullptr;
  }
  auto h = std::make_shared<HelperProcess>();
  h->fd = fds[0];
  h->launcher = pid;
  disk_cache::count(disk_cache::Event::HelperStart);
  return h;
}

}  // namespace

std::shared_ptr<HelperProcess> helper_for(const std::string& helper, const DeviceInfo& info,
                                          int session_nice) {
  static std::mutex mutex;
  // Never destroyed before the Contexts that may still use it: leaked on purpose, and the
  // helpers see their sockets close when the process exits.
  static auto* helpers = new std::map<std::string, std::shared_ptr<HelperProcess>>();
  const std::string identity = helper_identity(helper, info);
  std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<HelperProcess>& h = (*helpers)[identity];
  if (h) {
    std::lock_guard<std::mutex> hold(h->mutex);
    h->collect();
    if (!h->ended) return h;
  }
  h = spawn_helper(helper, info, session_nice);
  return h;
}

bool start_helper_ahead(const DeviceInfo& info, double wait_seconds) {
  const BuilderSetting setting = builder_setting();
  if (setting.mode != BuildMode::Process || !is_executable(setting.helper) ||
      disk_cache::directory().empty())
    return false;
  std::shared_ptr<HelperProcess> h;
  // A helper that has gone idle is found out by the send; the second try starts a new one.
  for (int attempt = 0; attempt < 2; ++attempt) {
    h = helper_for(setting.helper, info,
                   setting.session_nice_given ? setting.session_nice : kStartedAheadSessionNice);
    if (!h) return false;
    std::lock_guard<std::mutex> lock(h->mutex);
    if (h->warm_id) break;
    const unsigned id = h->next_id++;
    h->said[id];
    if (h->send(std::to_string(id) + "\twarm\n")) {
      h->warm_id = id;
      break;
    }
    h->said.erase(id);
    h.reset();
  }
  if (!h) return false;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(h->mutex);
      if (!h->warm) {
        h->collect();
        auto it = h->said.find(h->warm_id);
        if (it != h->said.end() && it->second.find("warm\n") != std::string::npos) {
          h->warm = true;
          h->said.erase(it);
        } else if (it != h->said.end() && it->second.find("failed: ") != std::string::npos) {
          return false;  // the device did not open there; a job would fail the same way
        }
      }
      if (h->warm) return true;
      if (h->ended) return false;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
        wait_seconds)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace clshade
