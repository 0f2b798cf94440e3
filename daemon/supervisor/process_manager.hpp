// Starting, reaping, restarting and stopping the supervised child processes. Death comes from the kernel
// (waitpid on our own children: the exit status or signal); the restart policy applies exponential backoff and
// gives up after max_restarts within the window (a crash loop). Children get PR_SET_PDEATHSIG so they never
// outlive a killed supervisor.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "daemon/supervisor/deployment_config.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::daemon {

struct ChildStatus {
  ProcessConfig config;
  pid_t pid = -1;
  ipc::SupervisedState state = ipc::SupervisedState::kNotStarted;
  uint32_t restarts = 0;
  std::deque<int64_t> restart_times_ns;  // wall time of recent restarts, for the crash-loop window
  int64_t restart_at_ns = -1;            // pending restart (wall), -1 if none
  // Lockstep: the pending restart also waits until the stack's clock reaches this (simulated ns; -1 = no
  // such wait), so that a restarted process is away at least its backoff of the robot's time, however fast or
  // slow the machine runs the simulation (a wall-time backoff alone is a few ms of robot time on a loaded
  // VM).
  int64_t restart_at_clock_ns = -1;
  int last_exit_code = -1;
  int last_signal = 0;
  int64_t started_ns = 0;                // wall
  int64_t last_change_ns = 0;
  std::string reason;
};

struct ExitEvent {
  int index;
  int exit_code;  // -1 if signalled
  int signal;     // 0 if exited
  std::string description;
};

class ProcessManager {
 public:
  // `standard_args(config)` returns the arguments every child gets before its own (stack, name, clock, rate...).
  ProcessManager(std::vector<ProcessConfig> processes, std::string bin_dir,
                 std::function<std::vector<std::string>(const ProcessConfig&)> standard_args);

  void StartAll(int64_t now_ns);
  // Reaps exited children (non-blocking) and schedules restarts per policy. Returns what exited.
  // `clock_now_ns` ≥ 0: the lockstep clock's time, which the backoff is also counted on (not for the clock
  // master: with it dead the clock stands still).
  std::vector<ExitEvent> Reap(int64_t now_ns, int64_t clock_now_ns = -1);
  // Starts children whose restart backoff has elapsed. Returns their indices.
  // `clock_advancing`: the lockstep clock moves (else its gate is ignored and only the wall backoff counts,
  // so a stalled clock cannot keep a process down forever).
  std::vector<int> RestartDue(int64_t now_ns, int64_t clock_now_ns = -1, bool clock_advancing = false);
  // Kills a child that is alive but hung (SIGKILL); Reap() then sees it die and applies the policy.
  void KillHung(int index, int64_t now_ns, const std::string& reason);
  // SIGTERM to every child, wait up to timeout, then SIGKILL and reap.
  void StopAll(double timeout_s);

  std::vector<ChildStatus>& children() { return children_; }
  const std::vector<ChildStatus>& children() const { return children_; }
  std::string ResolveExecutable(const std::string& exe) const;

 private:
  bool Spawn(int index, int64_t now_ns);
  std::vector<ChildStatus> children_;
  std::string bin_dir_;
  std::function<std::vector<std::string>(const ProcessConfig&)> standard_args_;
};

}  // namespace locomanip::daemon
