// Field tables of ipc/messages/system.hpp (message_layout.hpp says how they are checked against the structs).
#include "ipc/messages/system.hpp"
#include "record/layout_lists.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {
#define F LOCOMANIP_RECORD_FIELD

LOCOMANIP_RECORD_LAYOUT(ipc::ChannelAge, F(name), F(age_ns), F(freshness), F(reserved));
LOCOMANIP_RECORD_LAYOUT(ipc::NamedCounter, F(name), F(value));
LOCOMANIP_RECORD_LAYOUT(ipc::ProcessHealth, F(header), F(name), F(pid), F(state), F(heartbeat), F(period_ns),
                        F(cycles), F(skipped_cycles), F(overruns), F(achieved_rate_hz), F(cycle_last_us),
                        F(cycle_p50_us), F(cycle_p99_us), F(cycle_max_us), F(wake_late_p99_us), F(num_inputs),
                        F(num_counters), F(inputs), F(counters), F(fault_code), F(reserved), F(status_text));
LOCOMANIP_RECORD_LAYOUT(ipc::SupervisorStatus, F(header), F(mode), F(num_processes), F(mode_changes),
                        F(mode_since_ns), F(supervisor_heartbeat), F(reason), F(stack), F(config_path));
LOCOMANIP_RECORD_LAYOUT(ipc::OperatorRequest, F(header), F(command), F(reserved), F(who));
LOCOMANIP_RECORD_LAYOUT(ipc::OperatorReply, F(header), F(accepted), F(mode), F(message));
LOCOMANIP_RECORD_LAYOUT(ipc::LogEvent, F(header), F(level), F(code), F(value0), F(value1), F(text));
LOCOMANIP_RECORD_LAYOUT(ipc::SupervisedProcess, F(name), F(pid), F(state), F(restarts), F(critical),
                        F(nominal_rate_hz), F(last_exit_code), F(last_signal), F(reserved), F(last_change_ns),
                        F(reason));
LOCOMANIP_RECORD_LAYOUT(ipc::SupervisedProcesses, F(header), F(count), F(clock_lockstep), F(processes));

#undef F

std::vector<const MessageLayout*> SystemMessageLayouts() {
  static constexpr MessageLayout kProcessHealth = MakeMessageLayout<ipc::ProcessHealth>();
  static constexpr MessageLayout kSupervisorStatus = MakeMessageLayout<ipc::SupervisorStatus>();
  static constexpr MessageLayout kOperatorRequest = MakeMessageLayout<ipc::OperatorRequest>();
  static constexpr MessageLayout kOperatorReply = MakeMessageLayout<ipc::OperatorReply>();
  static constexpr MessageLayout kLogEvent = MakeMessageLayout<ipc::LogEvent>();
  static constexpr MessageLayout kSupervisedProcesses = MakeMessageLayout<ipc::SupervisedProcesses>();
  return {&kProcessHealth, &kSupervisorStatus, &kOperatorRequest,
          &kOperatorReply, &kLogEvent,         &kSupervisedProcesses};
}

}  // namespace locomanip::record
