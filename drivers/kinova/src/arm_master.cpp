// ArmCanMaster: torque-mode entry per joint, the 500 Hz command/feedback exchange and the stale-input
// watchdog.
#include "drivers/kinova/arm_master.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace locomanip::kinova {
namespace {

void Require(bool ok, const char* field, const std::string& expectation) {
  if (!ok) throw std::invalid_argument(std::string("ArmCanMasterConfig.") + field + ": " + expectation);
}

}  // namespace

const char* ToString(MasterPhase phase) noexcept {
  switch (phase) {
    case MasterPhase::kIdle:
      return "idle";
    case MasterPhase::kEntering:
      return "entering";
    case MasterPhase::kRunning:
      return "running";
    case MasterPhase::kFault:
      return "fault";
    case MasterPhase::kFailed:
      return "failed";
  }
  return "invalid";
}

const char* ToString(JointLink link) noexcept {
  switch (link) {
    case JointLink::kIdle:
      return "idle";
    case JointLink::kConfigure:
      return "configure";
    case JointLink::kProbe:
      return "probe";
    case JointLink::kSwitch:
      return "switch";
    case JointLink::kTorque:
      return "torque";
    case JointLink::kFault:
      return "fault";
    case JointLink::kFailed:
      return "failed";
  }
  return "invalid";
}

ArmCanMaster::ArmCanMaster(const ArmCanMasterConfig& config) : config_(config) {
  for (int j = 0; j < kNumJoints; ++j) {
    const double m = config.max_torque[static_cast<std::size_t>(j)];
    // The command torque field carries ±32.767 N·m (PROTOCOL.md), so a larger clip limit could not be
    // encoded.
    Require(std::isfinite(m) && m > 0.0 && m <= 32.767, "max_torque",
            "joint " + std::to_string(j + 1) + " is " + std::to_string(m) + ", expected (0, 32.767] N·m");
  }
  Require(config.speed_fraction > 0.0 && config.speed_fraction <= 1.0, "speed_fraction",
          std::to_string(config.speed_fraction) + ", expected (0, 1]");
  Require(config.reply_timeout_ns > 0, "reply_timeout_ns", "must be > 0");
  Require(config.max_retries >= 0, "max_retries", "must be >= 0");
  Require(config.input_stale_ns > 0, "input_stale_ns", "must be > 0");
  Require(config.feedback_stale_ns > 0, "feedback_stale_ns", "must be > 0");
  Require(config.finger_period_steps >= 1, "finger_period_steps", "must be >= 1");
  Require(std::isfinite(config.finger_max_speed) && config.finger_max_speed >= 0.0 &&
              config.finger_max_speed <= 65.535,
          "finger_max_speed", "expected [0, 65.535] rad/s");
}

void ArmCanMaster::Start(int64_t now_ns) noexcept {
  started_ = true;
  for (int j = 0; j < kNumJoints; ++j) {
    links_[static_cast<std::size_t>(j)].holding = true;
    GoTo(j, JointLink::kConfigure, now_ns);
  }
  phase_ = ComputePhase();
}

void ArmCanMaster::ClearFaults() noexcept {
  for (int j = 0; j < kNumJoints; ++j)
    if (links_[static_cast<std::size_t>(j)].step == JointLink::kFault)
      links_[static_cast<std::size_t>(j)].clear_due = true;
  for (int f = 0; f < kNumFingers; ++f)
    if (fingers_[static_cast<std::size_t>(f)].fault != ErrorCode::kNone)
      finger_links_[static_cast<std::size_t>(f)].clear_due = true;
}

bool ArmCanMaster::FeedbackStale(int joint, int64_t now_ns) const noexcept {
  const JointState& s = joints_[static_cast<std::size_t>(joint)];
  return s.stamp_ns < 0 || now_ns - s.stamp_ns > config_.feedback_stale_ns;
}

void ArmCanMaster::GoTo(int j, JointLink step, int64_t now_ns) noexcept {
  Link& l = links_[static_cast<std::size_t>(j)];
  l.step = step;
  l.retries = 0;
  l.request_due = step == JointLink::kConfigure || step == JointLink::kProbe || step == JointLink::kSwitch;
  l.deadline_ns = now_ns;
}

MasterPhase ArmCanMaster::ComputePhase() const noexcept {
  if (!started_) return MasterPhase::kIdle;
  bool all_torque = true, any_fault = false;
  for (const Link& l : links_) {
    if (l.step == JointLink::kFailed) return MasterPhase::kFailed;
    any_fault = any_fault || l.step == JointLink::kFault;
    all_torque = all_torque && l.step == JointLink::kTorque;
  }
  if (any_fault) return MasterPhase::kFault;
  return all_torque ? MasterPhase::kRunning : MasterPhase::kEntering;
}

void ArmCanMaster::Push(const Message& m, FrameBatch* tx) noexcept {
  can_frame frame;
  if (Encode(m, &frame) != CodecStatus::kOk) {
    ++counters_.encode_failures;
    return;
  }
  if (tx->Push(frame)) {
    ++counters_.frames_sent;
  } else {
    ++counters_.tx_overflow;
  }
}

// ---- Receive side ----

void ArmCanMaster::HandleFrame(const can_frame& frame, int64_t now_ns) noexcept {
  Message m;
  if (DecodeCounted(frame, Receiver::kMaster, &m, &codec_stats_) != CodecStatus::kOk) {
    ++counters_.frames_rejected;
    return;
  }
  ++counters_.frames_received;
  switch (m.function) {
    case Function::kJointFeedback:
      OnJointFeedback(JointIndex(m.address), m.joint_feedback, now_ns);
      break;
    case Function::kFingerFeedback: {
      const int f = FingerIndex(m.address);
      FingerState& s = fingers_[static_cast<std::size_t>(f)];
      s.q = m.finger_feedback.q;
      s.dq = m.finger_feedback.dq;
      s.current = m.finger_feedback.current;
      s.temperature = m.finger_feedback.temperature;
      s.mode = m.finger_feedback.mode;
      s.stamp_ns = now_ns;
      ++s.feedback_count;
      ++counters_.finger_feedback;
      finger_links_[static_cast<std::size_t>(f)].outstanding = false;
      break;
    }
    case Function::kErrorReport:
      OnErrorReport(m.address, m.error_report, now_ns);
      break;
    case Function::kModeSwitchReply: {
      const int j = JointIndex(m.address);
      Link& l = links_[static_cast<std::size_t>(j)];
      if (l.step != JointLink::kSwitch) break;
      if (m.mode_switch_reply.result == ModeSwitchResult::kNowTorque) {
        GoTo(j, JointLink::kTorque, now_ns);
      } else {
        ++counters_.mode_switch_refused;  // resent when the reply deadline passes
      }
      break;
    }
    case Function::kAck: {
      const int j = JointIndex(m.address);
      if (j < 0 || m.ack.acked != Function::kTorqueSafetyConfig) break;
      if (links_[static_cast<std::size_t>(j)].step != JointLink::kConfigure) break;
      if (m.ack.result == AckResult::kAccepted) {
        GoTo(j, JointLink::kProbe, now_ns);
      } else {
        links_[static_cast<std::size_t>(j)].step = JointLink::kFailed;
        ++counters_.handshake_failures;
      }
      break;
    }
    default:
      break;  // master → device functions never decode for Receiver::kMaster
  }
}

void ArmCanMaster::OnJointFeedback(int j, const JointFeedback& fb, int64_t now_ns) noexcept {
  JointState& s = joints_[static_cast<std::size_t>(j)];
  Link& l = links_[static_cast<std::size_t>(j)];
  s.q = fb.q;
  s.dq = fb.dq;
  s.tau = fb.tau;
  s.temperature = fb.temperature;
  s.mode = fb.mode;
  s.saturated = fb.saturated;
  s.stamp_ns = now_ns;
  ++s.feedback_count;

  // Sequence accounting: a feedback frame answers the latest command if it echoes its sequence number (mod
  // 4).
  if (l.outstanding) {
    if (fb.seq_echo == (l.seq & 3u)) {
      l.outstanding = false;
      ++counters_.feedback_on_time;
    } else {
      ++counters_.feedback_late;
    }
  } else if (l.step != JointLink::kProbe) {
    ++counters_.feedback_unsolicited;
  }

  if (fb.mode == JointMode::kFault && l.step != JointLink::kFault && l.step != JointLink::kFailed &&
      l.step != JointLink::kIdle) {
    l.step = JointLink::kFault;  // the error report with the code follows (or came first)
    return;
  }
  switch (l.step) {
    case JointLink::kProbe:
      l.q_hold = fb.q;
      l.holding = true;
      GoTo(j, JointLink::kSwitch, now_ns);
      break;
    case JointLink::kTorque:
      if (fb.mode == JointMode::kSafeHold || fb.mode == JointMode::kPosition) {
        // The actuator left torque mode by itself (its command watchdog): hold here and enter again.
        ++counters_.actuator_dropouts;
        l.q_hold = fb.q;
        l.holding = true;
        GoTo(j, JointLink::kSwitch, now_ns);
      }
      break;
    default:
      break;
  }
}

void ArmCanMaster::OnErrorReport(uint8_t address, const ErrorReport& report, int64_t now_ns) noexcept {
  ++counters_.error_reports;
  const int j = JointIndex(address);
  const int f = FingerIndex(address);
  if (report.code != ErrorCode::kNone) {
    if (j >= 0) {
      JointState& s = joints_[static_cast<std::size_t>(j)];
      Link& l = links_[static_cast<std::size_t>(j)];
      if (s.fault == ErrorCode::kNone) ++counters_.faults_raised;
      s.fault = report.code;
      if (l.step != JointLink::kIdle && l.step != JointLink::kFailed) l.step = JointLink::kFault;
    } else {
      FingerState& s = fingers_[static_cast<std::size_t>(f)];
      if (s.fault == ErrorCode::kNone) ++counters_.faults_raised;
      s.fault = report.code;
      s.mode = JointMode::kFault;
    }
    return;
  }
  // Code 0: the device cleared its fault (reply to clear fault). A joint enters torque mode again from the
  // probe.
  if (j >= 0) {
    joints_[static_cast<std::size_t>(j)].fault = ErrorCode::kNone;
    Link& l = links_[static_cast<std::size_t>(j)];
    if (l.step == JointLink::kFault) {
      l.holding = true;
      GoTo(j, JointLink::kProbe, now_ns);
    }
  } else {
    fingers_[static_cast<std::size_t>(f)].fault = ErrorCode::kNone;
    fingers_[static_cast<std::size_t>(f)].mode = JointMode::kPosition;
  }
}

// ---- One cycle ----

// Commands of the previous Step that got no feedback are lost (a later reply counts as late).
void ArmCanMaster::ExpireOutstandingCommands() noexcept {
  for (Link& l : links_) {
    if (l.outstanding) {
      ++counters_.feedback_missing;
      l.outstanding = false;
    }
  }
}

// A joint in torque mode whose feedback stopped is treated as lost: it re-enters at kSwitch, so every joint
// holds, and the switch request is retried within the usual budget (the actuator answers 0x101 at once if it
// is still in torque mode; if it never answers, the joint ends kFailed).
void ArmCanMaster::DropJointsWithStaleFeedback(int64_t now_ns) noexcept {
  for (int j = 0; j < kNumJoints; ++j) {
    Link& l = links_[static_cast<std::size_t>(j)];
    if (l.step == JointLink::kTorque && FeedbackStale(j, now_ns)) {
      ++counters_.feedback_timeouts;
      l.holding = true;
      l.q_hold = joints_[static_cast<std::size_t>(j)].q;
      GoTo(j, JointLink::kSwitch, now_ns);
    }
  }
}

// Handshake deadlines: resend, or give the joint up after max_retries resends.
void ArmCanMaster::CheckHandshakeDeadlines(int64_t now_ns) noexcept {
  for (int j = 0; j < kNumJoints; ++j) {
    Link& l = links_[static_cast<std::size_t>(j)];
    const bool waiting =
        l.step == JointLink::kConfigure || l.step == JointLink::kProbe || l.step == JointLink::kSwitch;
    if (!waiting || l.request_due || now_ns < l.deadline_ns) continue;
    if (l.retries >= config_.max_retries) {
      l.step = JointLink::kFailed;
      ++counters_.handshake_failures;
      continue;
    }
    ++l.retries;
    ++counters_.handshake_resends;
    l.request_due = true;
  }
}

// The controller input is fresh (the master's own watchdog): stamped within input_stale_ns, torques finite.
bool ArmCanMaster::InputFresh(int64_t now_ns, const ArmInput& input) const noexcept {
  const int64_t age = now_ns - input.stamp_ns;
  bool fresh = age >= 0 && age <= config_.input_stale_ns;
  for (double t : input.tau) fresh = fresh && std::isfinite(t);
  return fresh;
}

// Per-cycle joint commands: torque (clamped to max_torque) if `torque`, otherwise hold.
void ArmCanMaster::SendJointCommands(const ArmInput& input, bool torque, FrameBatch* tx) noexcept {
  for (int j = 0; j < kNumJoints; ++j) {
    Link& l = links_[static_cast<std::size_t>(j)];
    if (l.step != JointLink::kSwitch && l.step != JointLink::kTorque) continue;
    const auto uj = static_cast<std::size_t>(j);
    Message m{};
    m.function = Function::kTorqueCommand;
    m.address = kJointAddress[uj];
    if (torque) {
      const double limit = config_.max_torque[uj];
      const double tau = std::clamp(input.tau[uj], -limit, limit);
      if (tau != input.tau[uj]) ++counters_.input_clamped;
      m.torque_command.mode = CommandMode::kTorque;
      m.torque_command.tau = tau;
      m.torque_command.q_ref = joints_[uj].q;
      l.holding = false;
    } else {
      if (!l.holding) {
        l.holding = true;
        l.q_hold = joints_[uj].q;  // hold where the joint was when the input went stale
      }
      m.torque_command.mode = CommandMode::kHold;
      m.torque_command.tau = 0.0;
      m.torque_command.q_ref = l.q_hold;
    }
    m.torque_command.seq = ++l.seq;
    Push(m, tx);
    l.outstanding = true;
    ++counters_.commands_sent;
  }
}

// The joints' handshake frames due this Step (a clear fault first), each starting its reply deadline.
void ArmCanMaster::SendHandshakeFrames(int64_t now_ns, FrameBatch* tx) noexcept {
  for (int j = 0; j < kNumJoints; ++j) {
    Link& l = links_[static_cast<std::size_t>(j)];
    const auto uj = static_cast<std::size_t>(j);
    if (l.clear_due) {
      l.clear_due = false;
      Message m{};
      m.function = Function::kClearFault;
      m.address = kJointAddress[uj];
      m.clear_fault.code = ErrorCode::kNone;
      Push(m, tx);
    }
    if (!l.request_due) continue;
    Message m{};
    m.address = kJointAddress[uj];
    switch (l.step) {
      case JointLink::kConfigure:
        m.function = Function::kTorqueSafetyConfig;
        m.torque_safety_config.max_torque = config_.max_torque[uj];
        m.torque_safety_config.speed_fraction = config_.speed_fraction;
        break;
      case JointLink::kProbe:
        m.function = Function::kGetFeedback;
        break;
      case JointLink::kSwitch:
        m.function = Function::kModeSwitchRequest;
        m.mode_switch_request.mode = RequestedMode::kTorque;
        break;
      default:
        continue;
    }
    Push(m, tx);
    l.request_due = false;
    l.deadline_ns = now_ns + config_.reply_timeout_ns;
  }
}

// Fingers: clear faults at once, position targets (clamped to the finger range) at the finger rate.
void ArmCanMaster::SendFingerFrames(const ArmInput& input, FrameBatch* tx) noexcept {
  for (int f = 0; f < kNumFingers; ++f) {
    FingerLink& fl = finger_links_[static_cast<std::size_t>(f)];
    if (!fl.clear_due) continue;
    fl.clear_due = false;
    Message m{};
    m.function = Function::kClearFault;
    m.address = kFingerAddress[static_cast<std::size_t>(f)];
    m.clear_fault.code = ErrorCode::kNone;
    Push(m, tx);
  }
  if (!started_ || finger_tick_++ % static_cast<uint64_t>(config_.finger_period_steps) != 0) return;
  for (int f = 0; f < kNumFingers; ++f) {
    const auto uf = static_cast<std::size_t>(f);
    const double target = input.finger_target[uf];
    if (!std::isfinite(target)) continue;
    FingerLink& fl = finger_links_[uf];
    if (fl.outstanding) ++counters_.finger_feedback_missing;
    Message m{};
    m.function = Function::kFingerCommand;
    m.address = kFingerAddress[uf];
    m.finger_command.q_target = std::clamp(target, kFingerOpenRad, kFingerClosedRad);
    if (m.finger_command.q_target != target) ++counters_.input_clamped;
    m.finger_command.max_speed = config_.finger_max_speed;
    m.finger_command.seq = ++fl.seq;
    Push(m, tx);
    fl.outstanding = true;
    ++counters_.finger_commands_sent;
  }
}

MasterPhase ArmCanMaster::Step(int64_t now_ns, const ArmInput& input, std::span<const can_frame> received,
                               FrameBatch* tx) noexcept {
  tx->Clear();
  ++counters_.steps;
  for (const can_frame& frame : received) HandleFrame(frame, now_ns);  // what arrived since the last Step
  ExpireOutstandingCommands();
  DropJointsWithStaleFeedback(now_ns);
  CheckHandshakeDeadlines(now_ns);
  phase_ = ComputePhase();
  const bool fresh = InputFresh(now_ns, input);
  input_stale_ = !fresh;
  const bool run = phase_ == MasterPhase::kRunning;
  if (run && !fresh) ++counters_.stale_input_steps;
  // The commands precede the handshake frames so that a joint's first switch request always follows a hold
  // command (the priming the actuator requires before it accepts torque mode).
  SendJointCommands(input, run && fresh, tx);
  SendHandshakeFrames(now_ns, tx);
  SendFingerFrames(input, tx);
  return phase_;
}

}  // namespace locomanip::kinova
