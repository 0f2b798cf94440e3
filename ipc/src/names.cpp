#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::ipc {

const char* ToString(Freshness f) noexcept {
  switch (f) {
    case Freshness::kFresh: return "fresh";
    case Freshness::kStale: return "stale";
    case Freshness::kWriterGone: return "writer-gone";
    case Freshness::kNoData: return "no-data";
    case Freshness::kAhead:
      return "ahead";
  }
  return "unknown";
}

const char* ToString(ProcessState s) noexcept {
  switch (s) {
    case ProcessState::kStarting: return "starting";
    case ProcessState::kRunning: return "running";
    case ProcessState::kStopping: return "stopping";
    case ProcessState::kFaulted: return "faulted";
  }
  return "unknown";
}

const char* ToString(SafetyMode m) noexcept {
  switch (m) {
    case SafetyMode::kStarting: return "STARTING";
    case SafetyMode::kStandby: return "STANDBY";
    case SafetyMode::kArmed: return "ARMED";
    case SafetyMode::kRunning: return "RUNNING";
    case SafetyMode::kFault: return "FAULT";
    case SafetyMode::kDamping: return "DAMPING";
    case SafetyMode::kStopped: return "STOPPED";
    case SafetyMode::kSettling:
      return "SETTLING";
  }
  return "UNKNOWN";
}

}  // namespace locomanip::ipc

namespace locomanip::ipc {
const char* ToString(SupervisedState s) noexcept {
  switch (s) {
    case SupervisedState::kNotStarted: return "not-started";
    case SupervisedState::kStarting: return "starting";
    case SupervisedState::kRunning: return "running";
    case SupervisedState::kHung: return "hung";
    case SupervisedState::kDead: return "dead";
    case SupervisedState::kFailed: return "failed";
    case SupervisedState::kStopped: return "stopped";
  }
  return "unknown";
}
}  // namespace locomanip::ipc
