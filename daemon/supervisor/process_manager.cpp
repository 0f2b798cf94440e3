#include "daemon/supervisor/process_manager.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/log.hpp"
#include "daemon/supervisor/process_command_line.hpp"

namespace locomanip::daemon {

ProcessManager::ProcessManager(std::vector<ProcessConfig> processes, std::string bin_dir,
                               std::function<std::vector<std::string>(const ProcessConfig&)> standard_args)
    : bin_dir_(std::move(bin_dir)), standard_args_(std::move(standard_args)) {
  for (auto& p : processes) {
    ChildStatus c;
    c.config = std::move(p);
    children_.push_back(std::move(c));
  }
}

std::string ProcessManager::ResolveExecutable(const std::string& exe) const {
  return ResolveProcessExecutable(bin_dir_, exe);
}

bool ProcessManager::Spawn(int index, int64_t now_ns) {
  ChildStatus& c = children_[static_cast<std::size_t>(index)];
  const std::string path = ResolveExecutable(c.config.executable);
  std::vector<std::string> args{path};
  for (auto& a : standard_args_(c.config)) args.push_back(a);
  for (auto& a : c.config.args) args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  if (::access(path.c_str(), X_OK) != 0) {
    c.state = ipc::SupervisedState::kFailed;
    c.reason = "executable not found: " + path;
    c.last_change_ns = now_ns;
    LOCOMANIP_LOG_ERROR("cannot start %s: %s is not an executable file", c.config.name.c_str(), path.c_str());
    return false;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    c.state = ipc::SupervisedState::kFailed;
    c.reason = std::string("fork failed: ") + std::strerror(errno);
    return false;
  }
  if (pid == 0) {
    // Child: die with the supervisor, restore default signal dispositions, exec.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGPIPE, SIG_DFL);
    ::execv(path.c_str(), argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", path.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  c.pid = pid;
  c.state = ipc::SupervisedState::kStarting;
  c.started_ns = now_ns;
  c.last_change_ns = now_ns;
  c.restart_at_ns = -1;
  c.reason = "started";
  LOCOMANIP_LOG_INFO("started %s (pid %d): %s", c.config.name.c_str(), pid, path.c_str());
  return true;
}

void ProcessManager::StartAll(int64_t now_ns) {
  for (std::size_t i = 0; i < children_.size(); ++i) Spawn(static_cast<int>(i), now_ns);
}

std::vector<ExitEvent> ProcessManager::Reap(int64_t now_ns, int64_t clock_now_ns) {
  std::vector<ExitEvent> events;
  for (;;) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) break;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      ChildStatus& c = children_[i];
      if (c.pid != pid) continue;
      ExitEvent e{static_cast<int>(i), -1, 0, ""};
      if (WIFEXITED(status)) {
        e.exit_code = WEXITSTATUS(status);
        e.description = "exited with status " + std::to_string(e.exit_code);
      } else if (WIFSIGNALED(status)) {
        e.signal = WTERMSIG(status);
        e.description = std::string("killed by signal ") + std::to_string(e.signal) + " (" + strsignal(e.signal) + ")";
      }
      c.pid = -1;
      c.last_exit_code = e.exit_code;
      c.last_signal = e.signal;
      c.last_change_ns = now_ns;
      const bool clean = e.exit_code == 0;
      const bool was_stopping = c.state == ipc::SupervisedState::kStopped;
      if (was_stopping) break;
      const bool want_restart = c.config.restart == RestartPolicy::kAlways ||
                                (c.config.restart == RestartPolicy::kOnFailure && !clean);
      // Crash-loop accounting: restarts within the window.
      const int64_t window = static_cast<int64_t>(c.config.restart_window_s * 1e9);
      while (!c.restart_times_ns.empty() && now_ns - c.restart_times_ns.front() > window)
        c.restart_times_ns.pop_front();
      if (!want_restart) {
        c.state = clean ? ipc::SupervisedState::kStopped : ipc::SupervisedState::kFailed;
        c.reason = e.description + (clean ? "" : "; restart policy: never");
      } else if (static_cast<int>(c.restart_times_ns.size()) >= c.config.max_restarts) {
        c.state = ipc::SupervisedState::kFailed;
        c.reason = e.description + "; crash loop: " + std::to_string(c.restart_times_ns.size()) +
                   " restarts within " + std::to_string(static_cast<int>(c.config.restart_window_s)) +
                   " s, giving up";
      } else {
        const double backoff = std::min(c.config.backoff_max_s,
                                        c.config.backoff_s * std::pow(2.0, static_cast<double>(c.restart_times_ns.size())));
        c.state = ipc::SupervisedState::kDead;
        c.restart_at_ns = now_ns + static_cast<int64_t>(backoff * 1e9);
        c.restart_at_clock_ns = clock_now_ns >= 0 && !c.config.clock_master
                                    ? clock_now_ns + static_cast<int64_t>(backoff * 1e9)
                                    : -1;
        c.reason = e.description + "; restarting in " + std::to_string(static_cast<int>(backoff * 1000)) + " ms";
      }
      LOCOMANIP_LOG_WARN("%s (pid %d) %s", c.config.name.c_str(), pid, c.reason.c_str());
      events.push_back(e);
      break;
    }
  }
  return events;
}

std::vector<int> ProcessManager::RestartDue(int64_t now_ns, int64_t clock_now_ns, bool clock_advancing) {
  std::vector<int> started;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    ChildStatus& c = children_[i];
    if (c.state != ipc::SupervisedState::kDead || c.restart_at_ns < 0 || now_ns < c.restart_at_ns) continue;
    if (clock_advancing && c.restart_at_clock_ns >= 0 && clock_now_ns < c.restart_at_clock_ns) continue;
    c.restart_times_ns.push_back(now_ns);
    ++c.restarts;
    if (Spawn(static_cast<int>(i), now_ns)) started.push_back(static_cast<int>(i));
  }
  return started;
}

void ProcessManager::KillHung(int index, int64_t now_ns, const std::string& reason) {
  ChildStatus& c = children_[static_cast<std::size_t>(index)];
  if (c.pid <= 0) return;
  c.state = ipc::SupervisedState::kHung;
  c.reason = reason;
  c.last_change_ns = now_ns;
  LOCOMANIP_LOG_ERROR("%s (pid %d) is hung: %s; killing it", c.config.name.c_str(), c.pid, reason.c_str());
  ::kill(c.pid, SIGKILL);
}

void ProcessManager::StopAll(double timeout_s) {
  for (auto& c : children_) {
    if (c.pid > 0) {
      c.state = ipc::SupervisedState::kStopped;
      ::kill(c.pid, SIGTERM);
      ::kill(c.pid, SIGCONT);  // a SIGSTOPped child must run to handle SIGTERM
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    bool any = false;
    for (auto& c : children_) {
      if (c.pid <= 0) continue;
      int status;
      const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
      if (r == c.pid || (r < 0 && errno == ECHILD)) {
        c.pid = -1;
      } else {
        any = true;
      }
    }
    if (!any) return;
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (auto& c : children_) {
    if (c.pid <= 0) continue;
    LOCOMANIP_LOG_WARN("%s (pid %d) ignored SIGTERM for %.1f s; sending SIGKILL", c.config.name.c_str(), c.pid,
                       timeout_s);
    ::kill(c.pid, SIGKILL);
    ::waitpid(c.pid, nullptr, 0);
    c.pid = -1;
  }
}

}  // namespace locomanip::daemon
