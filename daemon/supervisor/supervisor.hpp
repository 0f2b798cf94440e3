// The supervisor (watchdog): runs the deployment's processes, watches them, owns the safety mode.
//
// Each 100 Hz cycle (wall clock, also when the stack runs on the lockstep clock):
//   1. reap exited children (death, from the kernel) and apply restart policies;
//   2. read every child's health record: heartbeat advancing (hang = no progress for hang_timeout; on the lockstep
//      clock the participant the clock master waits on is the one blamed), achieved rate within the band;
//   3. check the key channels' ages on the stack's clock;
//   4. serve operator requests (arm / disarm / damp / clear) from the "supervisor.requests" mailbox;
//   5. step the safety state machine and publish "supervisor.status" (mode + reason) and "supervisor.processes";
//   6. kick the systemd watchdog and update STATUS=;
//   7. sample every channel into the black box (black_box.hpp), which is written to disk when the stack enters
//      FAULT or on SIGUSR1.
// Drivers read supervisor.status and command their safe states in FAULT/DAMPING/STANDBY or when it goes stale.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/preflight/finding.hpp"
#include "daemon/supervisor/black_box.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "daemon/supervisor/process_manager.hpp"
#include "daemon/supervisor/safety_state_machine.hpp"
#include "daemon/supervisor/systemd_notify.hpp"
#include "ipc/channel_peek.hpp"
#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/mailbox.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::daemon {

class Supervisor {
 public:
  // Set-up: reclaims stale segments of the stack (refuses if another instance is live), attaches shared
  // memory, applies real-time settings, runs the preflight checks that need no DDS
  // (daemon/preflight/startup_checks.hpp: every finding logged; a critical one refuses arming until an arm
  // request finds it gone). Throws std::runtime_error with a precise message on failure.
  Supervisor(DeploymentConfig config, std::string bin_dir);
  ~Supervisor();
  // Runs until SIGTERM/SIGINT. Returns the process exit code (0 normal stop).
  int Run();

 private:
  struct Watch {
    std::unique_ptr<ipc::LatestReader<ipc::ProcessHealth>> health;
    uint64_t last_heartbeat = 0;
    int64_t heartbeat_change_wall_ns = 0;
    int64_t heartbeat_change_clock_ns = 0;  // the stack's clock at that moment (lockstep: simulated time)
    int64_t up_since_wall_ns = -1;  // first heartbeat of the current pid
    int32_t health_pid = 0;
    std::vector<std::optional<ipc::ChannelPeek>> channels;
    std::string fault;             // current fault text for this process, empty if none
    bool off_rate = false;         // its achieved rate is outside the band (reported once per episode)
  };

  void Cycle(int64_t now_wall);
  void CheckHealth(int64_t now_wall, int64_t now_clock);
  void ServeRequests(int64_t now_wall);
  void Publish(int64_t now_wall);
  int64_t StackClockNow() const;
  bool FaultActive(std::string* text) const;
  std::string EStopText() const;
  void StepBlackBox(int64_t now_wall, bool fault_entered);
  // Runs the preflight checks and sets the arm blocker; logs every finding (all) or only those that changed.
  void RunPreflight(bool log_all);
  void LogBlackBoxDump(const BlackBoxDump& d);

  DeploymentConfig config_;
  std::string bin_dir_;
  SafetyStateMachine safety_;
  ProcessManager processes_;
  SystemdNotifier systemd_;
  std::vector<Watch> watches_;
  std::unique_ptr<ipc::LatestWriter<ipc::SupervisorStatus>> status_writer_;
  std::unique_ptr<ipc::LatestWriter<ipc::SupervisedProcesses>> table_writer_;
  std::unique_ptr<ipc::Mailbox<ipc::OperatorRequest, ipc::OperatorReply>> requests_;
  std::unique_ptr<ipc::EStopLatch> estop_;  // the supervisor-free e-stop path, read every cycle
  std::unique_ptr<BlackBox> black_box_;
  preflight::Findings preflight_;
  int64_t start_wall_ns_ = 0;
  bool startup_done_ = false;
  uint64_t heartbeat_ = 0;
  int64_t last_clock_now_ = -1;
  int64_t clock_change_wall_ns_ = 0;
};

}  // namespace locomanip::daemon
