// Messages of the stack's own plumbing: process health, the supervisor's safety mode, operator requests, log
// events. Layouts are fixed: change a field → bump kVersion (the static_asserts catch a forgotten size change).
#pragma once

#include <cstdint>

#include "ipc/message.hpp"

namespace locomanip::ipc {

// Fixed-size, NUL-terminated text field helpers (no std::string in shared memory).
template <std::size_t N>
void CopyText(char (&dst)[N], const char* src) noexcept {
  std::size_t i = 0;
  for (; src != nullptr && src[i] != '\0' && i + 1 < N; ++i) dst[i] = src[i];
  for (; i < N; ++i) dst[i] = '\0';
}

enum class ProcessState : uint32_t { kStarting = 0, kRunning = 1, kStopping = 2, kFaulted = 3 };
const char* ToString(ProcessState s) noexcept;

// The age of one input channel as a consumer sees it (the consumer enforces its own timeout; this is for health).
struct ChannelAge {
  char name[24];
  int64_t age_ns;       // now - stamp of newest message; -1 when no data
  uint32_t freshness;   // ipc::Freshness
  uint32_t reserved;
};
static_assert(sizeof(ChannelAge) == 40);

struct NamedCounter {
  char name[24];
  uint64_t value;
};
static_assert(sizeof(NamedCounter) == 32);

inline constexpr int kMaxHealthInputs = 8;
inline constexpr int kMaxHealthCounters = 8;

// Published by every process at ~10 Hz on channel "health.<process>". The heartbeat advances inside the loop body.
struct ProcessHealth {
  static constexpr char kTypeName[] = "locomanip.ProcessHealth";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  char name[32];
  int32_t pid;
  ProcessState state;
  uint64_t heartbeat;        // +1 per loop cycle, from inside the cycle
  int64_t period_ns;         // nominal
  uint64_t cycles;           // cycles executed
  uint64_t skipped_cycles;   // whole periods skipped after overruns (phase kept)
  uint64_t overruns;         // cycles whose body took longer than the period
  float achieved_rate_hz;    // over the last statistics window, on the process's own clock
  float cycle_last_us;       // body execution time
  float cycle_p50_us;
  float cycle_p99_us;
  float cycle_max_us;
  float wake_late_p99_us;    // wake-up lateness vs the due time
  uint32_t num_inputs;
  uint32_t num_counters;
  ChannelAge inputs[kMaxHealthInputs];
  NamedCounter counters[kMaxHealthCounters];
  uint32_t fault_code;       // process-specific, 0 = none
  uint32_t reserved;
  char status_text[64];
};
static_assert(sizeof(ProcessHealth) == 32 + 32 + 8 + 8 + 8 + 8 + 8 + 8 + 24 + 8 + 8 * 40 + 8 * 32 + 8 + 64);

enum class SafetyMode : uint32_t {
  kStarting = 0,
  kStandby = 1,
  kArmed = 2,
  kRunning = 3,
  kFault = 4,
  kDamping = 5,
  kStopped = 6,
  kSettling = 7,  // a fault with the leg chain intact: the Go2 driver lowers the trunk, then DAMPING
};
const char* ToString(SafetyMode m) noexcept;

// Published by the supervisor on "supervisor.status" (latest value). Drivers read `mode` and go to their safe
// states on kFault/kDamping or when this channel goes stale.
struct SupervisorStatus {
  static constexpr char kTypeName[] = "locomanip.SupervisorStatus";
  static constexpr uint32_t kVersion = 2;  // 2: SafetyMode::kSettling
  MsgHeader header;
  SafetyMode mode;
  uint32_t num_processes;
  uint64_t mode_changes;
  int64_t mode_since_ns;
  uint64_t supervisor_heartbeat;
  char reason[128];
  char stack[32];
  char config_path[128];
};
static_assert(sizeof(SupervisorStatus) == 32 + 8 + 8 + 8 + 8 + 128 + 32 + 128);

// kDamp settles first where it can (SETTLING, then DAMPING); kDampNow damps at once.
enum class OperatorCommand : uint32_t {
  kArm = 1,
  kDisarm = 2,
  kDamp = 3,
  kClear = 4,
  kStatus = 5,
  kDampNow = 6
};

struct OperatorRequest {
  static constexpr char kTypeName[] = "locomanip.OperatorRequest";
  static constexpr uint32_t kVersion = 2;  // 2: OperatorCommand::kDampNow
  MsgHeader header;
  OperatorCommand command;
  uint32_t reserved;
  char who[32];
};
static_assert(sizeof(OperatorRequest) == 32 + 8 + 32);

// v2: message 256 bytes (128 cut "cannot arm from DAMPING (clear the fault first: <a 128-byte reason>)").
struct OperatorReply {
  static constexpr char kTypeName[] = "locomanip.OperatorReply";
  static constexpr uint32_t kVersion = 2;
  MsgHeader header;
  uint32_t accepted;  // 1 if the request changed or confirmed the mode
  SafetyMode mode;    // mode after the request
  char message[256];
};
static_assert(sizeof(OperatorReply) == 32 + 8 + 256);

enum class LogLevel : uint32_t { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

// Real-time loops push these into a ring ("log.<process>"); a non-real-time thread drains and prints them.
struct LogEvent {
  static constexpr char kTypeName[] = "locomanip.LogEvent";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  LogLevel level;
  uint32_t code;
  double value0;
  double value1;
  char text[80];
};
static_assert(sizeof(LogEvent) == 32 + 8 + 16 + 80);

}  // namespace locomanip::ipc

namespace locomanip::ipc {

enum class SupervisedState : uint32_t {
  kNotStarted = 0,
  kStarting = 1,   // spawned, no heartbeat yet
  kRunning = 2,
  kHung = 3,       // heartbeat stopped or rate out of band
  kDead = 4,       // exited; restart pending per policy
  kFailed = 5,     // restart policy exhausted (crash loop) or never came up
  kStopped = 6,    // stopped by the supervisor
};
const char* ToString(SupervisedState s) noexcept;

inline constexpr int kMaxSupervised = 16;

struct SupervisedProcess {
  char name[32];
  int32_t pid;
  SupervisedState state;
  uint32_t restarts;
  uint32_t critical;
  float nominal_rate_hz;
  int32_t last_exit_code;   // -1 if none
  int32_t last_signal;      // 0 if none
  uint32_t reserved;
  int64_t last_change_ns;
  char reason[64];
};
static_assert(sizeof(SupervisedProcess) == 32 + 8 + 8 + 8 + 8 + 8 + 64);

// The supervisor's table of its children, on "supervisor.processes".
struct SupervisedProcesses {
  static constexpr char kTypeName[] = "locomanip.SupervisedProcesses";
  static constexpr uint32_t kVersion = 1;
  MsgHeader header;
  uint32_t count;
  uint32_t clock_lockstep;  // 1 when the stack runs on the lockstep clock
  SupervisedProcess processes[kMaxSupervised];
};
static_assert(sizeof(SupervisedProcesses) == 32 + 8 + kMaxSupervised * sizeof(SupervisedProcess));

}  // namespace locomanip::ipc
