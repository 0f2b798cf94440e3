// ArmCanMaster: the driver side of the Kinova CAN protocol for the 4 joints (0x10–0x13) and 3 fingers
// (0x16–0x18). Pure logic: no threads, no clock reads, no I/O. The caller passes the time (int64 ns, wall or
// lockstep clock), the frames it received since the last call, and gets back the frames to send, so the same
// code runs on the robot, against the simulator and in deterministic tests.
//
// Life cycle (PROTOCOL.md "Torque-mode entry"):
//   Start(now) → per joint: kConfigure (0x208 safety config → ACK) → kProbe (get feedback → position)
//              → kSwitch (hold commands at the probed position every cycle + 0x203 switch request → 0x204
//              0x101) → kTorque. Each handshake step resends after reply_timeout_ns, at most max_retries
//              times, then the joint is kFailed. While not every joint is in kTorque, every joint in
//              kSwitch/kTorque gets hold commands; once all are, the phase is kRunning and the controller's
//              torques go out.
//   A joint that reports safe hold or position while in kTorque (its actuator watchdog tripped), or whose
//   feedback is missing for feedback_stale_ns, re-enters at kSwitch; a fault report puts it in kFault until
//   ClearFaults() and the actuator's "code 0" report, after which it re-enters at kProbe. In both cases every
//   joint holds meanwhile.
//
// Own watchdog: in kRunning, if the controller input is older than input_stale_ns (or has a non-finite
// torque, or a stamp in the future), the master sends hold commands at the position measured when the input
// went stale, so the actuators keep a fresh command (their 200 ms watchdog does not trip) and hold still.
// Torques beyond the configured safety max are clipped to it (and counted) rather than forwarded into an
// actuator torque fault.
//
// RT class: Step, Start, ClearFaults and the accessors are noexcept and allocation-free. The constructor
// validates the configuration and throws std::invalid_argument naming the field.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "drivers/kinova/codec.hpp"
#include "drivers/kinova/frame_batch.hpp"
#include "drivers/kinova/protocol.hpp"

namespace locomanip::kinova {

struct ArmCanMasterConfig {
  // Torque safety max per joint [N·m]: sent to the actuators in 0x208 and used to clip commands. Defaults are
  // the datasheet peak torques, 30.5 N·m for KA-75+ (J1–J3) and 6.8 N·m for KA-58 (J4), kinova.md §1.5.
  std::array<double, kNumJoints> max_torque = {30.5, 30.5, 30.5, 6.8};
  // 0x208 F[1]: fraction of the joint's max speed that raises a velocity fault; 1 = off (kinova.md §2.5).
  double speed_fraction = 1.0;
  int64_t reply_timeout_ns = 10'000'000;  // handshake reply wait before a resend: 5 cycles at 500 Hz
  int max_retries = 20;                   // resends per handshake step before the joint is kFailed
  int64_t input_stale_ns = 20'000'000;    // controller input older than this → hold (10 cycles at 500 Hz)
  // A joint in torque mode without feedback for this long is treated as lost and re-enters (see Step).
  int64_t feedback_stale_ns = 20'000'000;
  int finger_period_steps = 5;    // a finger command every 5th Step: 100 Hz at 500 Hz
  double finger_max_speed = 0.0;  // rad/s carried in finger commands; 0 = actuator default
};

inline constexpr double kNoFingerCommand = std::numeric_limits<double>::quiet_NaN();

struct ArmInput {
  int64_t stamp_ns = 0;                             // when the controller produced these values
  std::array<double, kNumJoints> tau{};             // N·m
  // rad in [0, 1.51]; NaN = send no finger command. The default is NaN, so a default input never opens the gripper.
  std::array<double, kNumFingers> finger_target = {kNoFingerCommand, kNoFingerCommand, kNoFingerCommand};
};

enum class MasterPhase : uint8_t { kIdle, kEntering, kRunning, kFault, kFailed };
enum class JointLink : uint8_t { kIdle, kConfigure, kProbe, kSwitch, kTorque, kFault, kFailed };
const char* ToString(MasterPhase phase) noexcept;
const char* ToString(JointLink link) noexcept;

struct JointState {
  double q = 0, dq = 0, tau = 0, temperature = 0;  // rad, rad/s, N·m, °C (last feedback)
  JointMode mode = JointMode::kPosition;
  ErrorCode fault = ErrorCode::kNone;  // last reported error code, kNone once cleared
  bool saturated = false;
  int64_t stamp_ns = -1;  // Step time at which the last feedback was consumed; -1 = never
  uint64_t feedback_count = 0;
};

struct FingerState {
  double q = 0, dq = 0, current = 0, temperature = 0;  // rad, rad/s, A, °C
  JointMode mode = JointMode::kPosition;
  ErrorCode fault = ErrorCode::kNone;
  int64_t stamp_ns = -1;
  uint64_t feedback_count = 0;
};

struct MasterCounters {
  uint64_t steps = 0;
  uint64_t frames_sent = 0;      // frames put into the tx batch
  uint64_t frames_received = 0;  // frames decoded successfully
  uint64_t frames_rejected = 0;  // frames the codec rejected (per kind: codec_stats())
  uint64_t encode_failures = 0;  // should stay 0: a value the master produced did not encode
  uint64_t tx_overflow = 0;
  uint64_t commands_sent = 0;
  uint64_t feedback_on_time = 0;  // feedback echoing the latest command
  uint64_t feedback_missing = 0;  // commands with no feedback by the next Step (late or lost)
  uint64_t feedback_late = 0;     // feedback that arrived after that, echoing an older command
                                  // (so lost ≈ feedback_missing − feedback_late)
  uint64_t feedback_unsolicited = 0;
  uint64_t finger_commands_sent = 0;
  uint64_t finger_feedback = 0;
  uint64_t finger_feedback_missing = 0;
  uint64_t error_reports = 0;  // every error report frame, code 0 included
  uint64_t faults_raised = 0;  // error reports that put a healthy device into fault
  uint64_t handshake_resends = 0;
  uint64_t handshake_failures = 0;
  uint64_t mode_switch_refused = 0;
  uint64_t actuator_dropouts = 0;  // joint reported leaving torque mode on its own (actuator watchdog)
  uint64_t feedback_timeouts = 0;  // joint in torque mode without feedback for feedback_stale_ns
  uint64_t stale_input_steps = 0;  // kRunning steps that sent holds because the input was stale or invalid
  uint64_t input_clamped = 0;      // torque or finger values clipped to their limits
};

class ArmCanMaster {
 public:
  explicit ArmCanMaster(const ArmCanMasterConfig& config = {});

  // Begin (or restart) the torque-mode entry of every joint.
  void Start(int64_t now_ns) noexcept;
  // Send clear fault to every faulted joint and finger on the next Step.
  void ClearFaults() noexcept;

  // One cycle: consume `received`, advance the handshakes and watchdog, fill `tx` (cleared first).
  MasterPhase Step(int64_t now_ns, const ArmInput& input, std::span<const can_frame> received,
                   FrameBatch* tx) noexcept;

  MasterPhase phase() const noexcept { return phase_; }
  JointLink link(int joint) const noexcept { return links_[static_cast<std::size_t>(joint)].step; }
  const JointState& joint(int joint) const noexcept { return joints_[static_cast<std::size_t>(joint)]; }
  const FingerState& finger(int finger) const noexcept { return fingers_[static_cast<std::size_t>(finger)]; }
  bool FeedbackStale(int joint, int64_t now_ns) const noexcept;
  bool input_stale() const noexcept { return input_stale_; }
  const MasterCounters& counters() const noexcept { return counters_; }
  const CodecStats& codec_stats() const noexcept { return codec_stats_; }
  const ArmCanMasterConfig& config() const noexcept { return config_; }

 private:
  struct Link {
    JointLink step = JointLink::kIdle;
    int retries = 0;
    int64_t deadline_ns = 0;
    bool request_due = false;  // send this step's handshake frame on the next Step
    bool clear_due = false;
    uint8_t seq = 0;           // last command sequence number sent
    bool outstanding = false;  // a command was sent and its feedback has not arrived
    bool holding = true;       // the last command was a hold
    double q_hold = 0.0;       // hold reference
  };
  struct FingerLink {
    uint8_t seq = 0;
    bool outstanding = false;
    bool clear_due = false;
  };

  void GoTo(int j, JointLink step, int64_t now_ns) noexcept;
  void HandleFrame(const can_frame& frame, int64_t now_ns) noexcept;
  void OnJointFeedback(int j, const JointFeedback& fb, int64_t now_ns) noexcept;
  void OnErrorReport(uint8_t address, const ErrorReport& report, int64_t now_ns) noexcept;
  void Push(const Message& m, FrameBatch* tx) noexcept;
  MasterPhase ComputePhase() const noexcept;
  // The parts of Step, in its order.
  void ExpireOutstandingCommands() noexcept;
  void DropJointsWithStaleFeedback(int64_t now_ns) noexcept;
  void CheckHandshakeDeadlines(int64_t now_ns) noexcept;
  bool InputFresh(int64_t now_ns, const ArmInput& input) const noexcept;
  void SendJointCommands(const ArmInput& input, bool torque, FrameBatch* tx) noexcept;
  void SendHandshakeFrames(int64_t now_ns, FrameBatch* tx) noexcept;
  void SendFingerFrames(const ArmInput& input, FrameBatch* tx) noexcept;

  ArmCanMasterConfig config_;
  bool started_ = false;
  MasterPhase phase_ = MasterPhase::kIdle;
  bool input_stale_ = false;
  uint64_t finger_tick_ = 0;
  std::array<Link, kNumJoints> links_{};
  std::array<FingerLink, kNumFingers> finger_links_{};
  std::array<JointState, kNumJoints> joints_{};
  std::array<FingerState, kNumFingers> fingers_{};
  MasterCounters counters_;
  CodecStats codec_stats_;
};

}  // namespace locomanip::kinova
