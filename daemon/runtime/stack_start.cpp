#include "daemon/runtime/stack_start.hpp"

#include <chrono>
#include <thread>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/log.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::runtime {

bool WaitForStackArmed(const std::string& stack, int64_t timeout_ns, const std::function<void()>& idle) {
  ipc::LatestReader<ipc::SupervisorStatus> status(stack, "supervisor.status");
  const int64_t deadline = MonotonicNowNs() + timeout_ns;
  while (!StopRequested().load()) {
    ipc::SupervisorStatus s;
    if (status.Read(&s) && (s.mode == ipc::SafetyMode::kArmed || s.mode == ipc::SafetyMode::kRunning)) return true;
    if (MonotonicNowNs() > deadline) return false;
    if (idle) idle();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool WaitForParkedParticipants(const LockstepMaster& master, int64_t timeout_ns) {
  std::string late;
  if (master.WaitForParked(timeout_ns, &late)) return true;
  Log(ipc::LogLevel::kWarn,
      "lockstep: %s not waiting for a first cycle %.0f s after the start; time starts without them",
      late.c_str(), static_cast<double>(timeout_ns) * 1e-9);
  return false;
}

}  // namespace locomanip::runtime
