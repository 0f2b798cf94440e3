// Claims about the protocol state machines, run in one process on a simulated 500 Hz clock, so every timing
// claim (200 ms watchdog, stale-input bound, retry timeouts) is checked exactly and deterministically.
//
// Bench: ArmCanMaster ↔ (optional frame filter) ↔ ActuatorEmulator ↔ a 4-joint damped-inertia plant. Per tick
// t:
//   master.Step(t, input, frames the emulator sent at t−2ms) → emulator.Step(t, master frames) → plant step.
#include <gtest/gtest.h>

#include <linux/can/error.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "alloc_guard.hpp"
#include "drivers/kinova/actuator_emulator.hpp"
#include "drivers/kinova/arm_master.hpp"
#include "drivers/kinova/arm_state_output.hpp"
#include "drivers/kinova/codec.hpp"

namespace locomanip::kinova {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kPeriod = 2 * kMs;  // 500 Hz
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Message Decoded(const can_frame& f) {
  Message m;
  EXPECT_EQ(Decode(f, Receiver::kAny, &m), CodecStatus::kOk);
  return m;
}

class Bench {
 public:
  explicit Bench(ArmCanMasterConfig mc = {}, ActuatorEmulatorConfig ec = {}) : master(mc), emulator(ec) {
    for (int j = 0; j < kNumJoints; ++j) q[static_cast<std::size_t>(j)] = 3.0 + 0.1 * j;  // near candle (π)
    for (int f = 0; f < kNumFingers; ++f) emulator.SetFingerMeasured(f, 0.2, 0.0, 0.0, 30.0);
    Measure();
    input.finger_target = {kNaN, kNaN, kNaN};
  }

  // Frame filters: return false to drop a frame (a lossy or dead link).
  std::function<bool(const can_frame&)> to_device = [](const can_frame&) { return true; };
  std::function<bool(const can_frame&)> to_master = [](const can_frame&) { return true; };
  // Frames appended to what the master sent this tick (injection of hand-made frames).
  std::vector<can_frame> inject;
  bool fresh_input = true;  // stamp the input with the current time

  void Tick() {
    t += kPeriod;
    if (fresh_input) input.stamp_ns = t;
    master.Step(t, input, from_emulator.view(), &master_tx);
    last_master_tx = master_tx;
    FrameBatch to_emu;
    for (const can_frame& f : master_tx.view())
      if (to_device(f)) to_emu.Push(f);
    for (const can_frame& f : inject) to_emu.Push(f);
    inject.clear();
    emulator.Step(t, to_emu.view(), &emulator_tx);
    from_emulator.Clear();
    for (const can_frame& f : emulator_tx.view()) {
      all_emulator_frames.push_back(f);
      if (to_master(f)) from_emulator.Push(f);
    }
    Plant();
  }
  void Run(int ticks) {
    for (int i = 0; i < ticks; ++i) Tick();
  }
  // Runs until the master is kRunning; returns the number of ticks taken, or -1.
  int RunUntilRunning(int max_ticks = 500) {
    for (int i = 1; i <= max_ticks; ++i) {
      Tick();
      if (master.phase() == MasterPhase::kRunning) return i;
    }
    return -1;
  }

  // Damped inertia per joint, I q̈ = τ − b q̇ (semi-implicit Euler); no gravity, so holds stay put.
  void Plant() {
    constexpr double kInertia = 0.1, kDamping = 1.0, dt = 1e-3 * kPeriod / kMs;
    for (int j = 0; j < kNumJoints; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const double tau = emulator.AppliedTorque(j);
      dq[uj] += dt * (tau - kDamping * dq[uj]) / kInertia;
      q[uj] += dt * dq[uj];
      applied[uj] = tau;
    }
    Measure();
  }
  void Measure() {
    for (int j = 0; j < kNumJoints; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      emulator.SetMeasured(j, q[uj], dq[uj], applied[uj], 35.0);
    }
  }

  std::vector<Message> MasterFrames(Function f) const {
    std::vector<Message> out;
    for (const can_frame& frame : last_master_tx.view()) {
      Message m = Decoded(frame);
      if (m.function == f) out.push_back(m);
    }
    return out;
  }
  int CountEmulatorFrames(Function f, uint8_t address) const {
    int n = 0;
    for (const can_frame& frame : all_emulator_frames) {
      Message m = Decoded(frame);
      if (m.function == f && m.address == address) ++n;
    }
    return n;
  }

  ArmCanMaster master;
  ActuatorEmulator emulator;
  ArmInput input;
  int64_t t = 0;
  FrameBatch master_tx, last_master_tx, emulator_tx, from_emulator;
  std::vector<can_frame> all_emulator_frames;
  std::array<double, kNumJoints> q{}, dq{}, applied{};
};

TEST(KinovaProtocol, HandshakeConfiguresProbesAndSwitchesEveryJointThen500HzExchangeLosesNothing) {
  Bench b;
  EXPECT_EQ(b.master.phase(), MasterPhase::kIdle);
  b.master.Start(b.t);
  const int ticks = b.RunUntilRunning();
  ASSERT_GT(ticks, 0) << "master phase " << ToString(b.master.phase());
  EXPECT_LE(ticks,
            5);  // configure → ACK, probe → feedback, hold + switch → 0x101: one tick each on a clean link
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(b.emulator.mode(j), JointMode::kTorque) << j;
    EXPECT_EQ(b.master.link(j), JointLink::kTorque) << j;
  }
  // The 0x208 safety config carried the datasheet peaks (kinova.md §1.5).
  EXPECT_DOUBLE_EQ(b.emulator.max_torque(0), 30.5);
  EXPECT_NEAR(b.emulator.max_torque(3), 6.8, 1e-6);
  EXPECT_EQ(b.master.counters().handshake_resends, 0u);

  // 2 s of sinusoidal torques at 500 Hz.
  const uint64_t sent_before = b.master.counters().commands_sent;
  const uint64_t on_time_before = b.master.counters().feedback_on_time;
  for (int i = 0; i < 1000; ++i) {
    for (int j = 0; j < kNumJoints; ++j)
      b.input.tau[static_cast<std::size_t>(j)] = 0.5 * std::sin(2 * M_PI * 1.0 * (b.t * 1e-9) + j);
    b.Tick();
    for (int j = 0; j < kNumJoints; ++j)  // the emulator applies exactly what was commanded (1 mN·m LSB)
      ASSERT_NEAR(b.emulator.AppliedTorque(j), b.input.tau[static_cast<std::size_t>(j)], 0.5e-3 + 1e-12);
  }
  const MasterCounters& c = b.master.counters();
  EXPECT_EQ(c.commands_sent - sent_before, 4000u);
  EXPECT_EQ(c.feedback_on_time - on_time_before, 4000u);
  EXPECT_EQ(c.feedback_missing, 0u);
  EXPECT_EQ(c.feedback_late, 0u);
  EXPECT_EQ(c.frames_rejected, 0u);
  EXPECT_EQ(c.encode_failures, 0u);
  EXPECT_EQ(b.emulator.counters().seq_gaps, 0u);
  EXPECT_EQ(b.emulator.counters().watchdog_trips, 0u);
  // The master's state is the plant's, one tick old, within wire resolution.
  for (int j = 0; j < kNumJoints; ++j) {
    const JointState& s = b.master.joint(j);
    EXPECT_EQ(s.mode, JointMode::kTorque);
    EXPECT_EQ(s.stamp_ns, b.t);
    EXPECT_NEAR(s.temperature, 35.0, 0.5);
    EXPECT_FALSE(b.master.FeedbackStale(j, b.t));
  }
}

TEST(KinovaProtocol, EmulatorEntersSafeHoldExactly200msAfterTheLastValidCommand) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.tau = {1.0, 1.0, 1.0, 1.0};
  b.Run(10);
  const int64_t last_command = b.t;
  b.to_device = [](const can_frame&) { return false; };  // the link to the actuators dies
  // 98 more ticks: 196 ms without a command, still torque mode.
  b.Run(98);
  ASSERT_EQ(b.t - last_command, 196 * kMs);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(b.emulator.mode(j), JointMode::kTorque) << j;
  b.Tick();  // 198 ms
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(b.emulator.mode(j), JointMode::kTorque) << j;
  const std::array<double, kNumJoints> q_at_trip_measured = b.q;
  b.Tick();  // 200 ms: watchdog trips at this Step
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(b.emulator.mode(j), JointMode::kSafeHold) << j;
  EXPECT_EQ(b.emulator.counters().watchdog_trips, 4u);
  // Safe hold = position hold at the position measured when the watchdog tripped; no commanded torque any
  // more.
  ActuatorEmulatorConfig ec;
  b.Run(200);
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const double expected = ec.hold_kp[uj] * (q_at_trip_measured[uj] - b.q[uj]) - ec.hold_kd[uj] * b.dq[uj];
    EXPECT_NEAR(b.emulator.AppliedTorque(j), expected, 1e-9) << j;
    EXPECT_NEAR(b.q[uj], q_at_trip_measured[uj], 0.01) << j;  // it holds there
  }
}

TEST(KinovaProtocol, MasterSendsHoldCommandsWhenItsInputGoesStaleAndResumesWithoutANewHandshake) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.tau = {0.2, -0.2, 0.2, -0.1};
  b.Run(5);
  b.fresh_input = false;  // the controller stops publishing; the stamp freezes
  const int64_t frozen = b.input.stamp_ns;
  // Within the 20 ms bound the master still forwards torques.
  while (b.t + kPeriod - frozen <= 20 * kMs) {
    b.Tick();
    for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
      EXPECT_EQ(m.torque_command.mode, CommandMode::kTorque);
  }
  b.Tick();  // 22 ms old: stale
  EXPECT_TRUE(b.master.input_stale());
  const auto holds = b.MasterFrames(Function::kTorqueCommand);
  ASSERT_EQ(holds.size(), 4u);
  for (const Message& m : holds) {
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
    EXPECT_EQ(m.torque_command.tau, 0.0);
    const int j = JointIndex(m.address);
    EXPECT_NEAR(m.torque_command.q_ref, b.master.joint(j).q, kPositionLsb);
  }
  // A whole second of stale input: holds keep the actuator watchdog fed, nothing trips, the arm stays put.
  const std::array<double, kNumJoints> q0 = b.q;
  b.Run(500);
  EXPECT_EQ(b.emulator.counters().watchdog_trips, 0u);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(b.emulator.mode(j), JointMode::kTorque);
    EXPECT_NEAR(b.q[static_cast<std::size_t>(j)], q0[static_cast<std::size_t>(j)], 0.02) << j;
  }
  EXPECT_GE(b.master.counters().stale_input_steps, 500u);
  // Input comes back: torque commands resume at once.
  b.fresh_input = true;
  const uint64_t resends = b.master.counters().handshake_resends;
  b.Tick();
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand)) {
    EXPECT_EQ(m.torque_command.mode, CommandMode::kTorque);
    EXPECT_NEAR(m.torque_command.tau, b.input.tau[static_cast<std::size_t>(JointIndex(m.address))], 1e-3);
  }
  EXPECT_EQ(b.master.phase(), MasterPhase::kRunning);
  EXPECT_EQ(b.master.counters().handshake_resends, resends);
}

TEST(KinovaProtocol, MasterHoldsOnNonFiniteOrFutureInputAndClipsTorquesToTheSafetyMax) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.tau = {0.0, kNaN, 0.0, 0.0};
  b.Tick();
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  b.input.tau = {0.0, 0.0, 0.0, 0.0};
  b.fresh_input = false;
  b.input.stamp_ns = b.t + 10 * kPeriod;  // from the future: a clock mix-up
  b.Tick();
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  b.fresh_input = true;
  b.input.tau = {100.0, -100.0, 0.0, 7.0};  // beyond 30.5 / 6.8
  const uint64_t clamped = b.master.counters().input_clamped;
  b.Tick();
  const auto cmds = b.MasterFrames(Function::kTorqueCommand);
  ASSERT_EQ(cmds.size(), 4u);
  EXPECT_NEAR(cmds[0].torque_command.tau, 30.5, 1e-9);
  EXPECT_NEAR(cmds[1].torque_command.tau, -30.5, 1e-9);
  EXPECT_NEAR(cmds[3].torque_command.tau, 6.8, 1e-9);
  EXPECT_EQ(b.master.counters().input_clamped - clamped, 3u);
  EXPECT_EQ(b.emulator.fault(0), ErrorCode::kNone);  // clipping keeps the actuators out of torque faults
  EXPECT_EQ(b.emulator.fault(3), ErrorCode::kNone);
}

TEST(KinovaProtocol, TorqueAboveTheActuatorSafetyMaxFaultsItUntilClearFaultThenTheJointReenters) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  // A frame from a misbehaving node (not the master, which clips): 7.5 N·m to J4, whose safety max is 6.8.
  can_frame bad;
  ASSERT_EQ(EncodeTorqueCommand(0x13, {b.q[3], 7.5, 200, CommandMode::kTorque}, &bad), CodecStatus::kOk);
  b.inject.push_back(bad);
  b.Tick();
  EXPECT_EQ(b.emulator.mode(3), JointMode::kFault);
  EXPECT_EQ(b.emulator.fault(3), ErrorCode::kTorque);
  EXPECT_EQ(b.CountEmulatorFrames(Function::kErrorReport, 0x13), 1);
  b.Tick();
  EXPECT_EQ(b.master.phase(), MasterPhase::kFault);
  EXPECT_EQ(b.master.link(3), JointLink::kFault);
  EXPECT_EQ(b.master.joint(3).fault, ErrorCode::kTorque);
  EXPECT_EQ(b.master.counters().faults_raised, 1u);
  // While one joint is faulted the others hold.
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand)) {
    EXPECT_NE(m.address, 0x13);  // the faulted joint gets no commands
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  }
  // The report repeats every 200 ms (ABR error resend time) while the fault stands.
  b.Run(100);
  EXPECT_EQ(b.CountEmulatorFrames(Function::kErrorReport, 0x13), 2);
  EXPECT_EQ(b.emulator.mode(3), JointMode::kFault);
  // Clear fault → code 0 report → the master probes and switches the joint again → running.
  b.master.ClearFaults();
  b.Tick();
  EXPECT_EQ(b.emulator.fault(3), ErrorCode::kNone);
  const int ticks = b.RunUntilRunning(50);
  ASSERT_GT(ticks, 0) << ToString(b.master.link(3));
  EXPECT_EQ(b.emulator.mode(3), JointMode::kTorque);
  EXPECT_EQ(b.master.joint(3).fault, ErrorCode::kNone);
}

TEST(KinovaProtocol, ActuatorWatchdogDropoutReportedInFeedbackMakesTheJointReenterTorqueMode) {
  ArmCanMasterConfig mc;
  mc.feedback_stale_ns = 1'000'000'000;  // the master does not notice the silence itself here
  Bench b(mc);
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  // Commands to J2 only are lost for 250 ms: its watchdog trips, the others carry on.
  b.to_device = [](const can_frame& f) { return (f.can_id & kAddressMask) != 0x11; };
  b.Run(125);
  EXPECT_EQ(b.emulator.mode(1), JointMode::kSafeHold);
  EXPECT_EQ(b.emulator.mode(0), JointMode::kTorque);
  // Every command to J2 went unanswered; the last one is counted lost at the next Step.
  EXPECT_EQ(b.master.counters().feedback_missing, 124u);
  b.to_device = [](const can_frame&) { return true; };
  b.Run(2);  // J2 answers the next command with "safe hold"; the master sees it one tick later
  EXPECT_EQ(b.master.counters().actuator_dropouts, 1u);
  EXPECT_EQ(b.master.link(1), JointLink::kSwitch);
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  ASSERT_GT(b.RunUntilRunning(50), 0);
  EXPECT_EQ(b.emulator.mode(1), JointMode::kTorque);
}

TEST(KinovaProtocol, MissingFeedbackMakesTheMasterHoldEveryJointAndRetryTheSilentOne) {
  ArmCanMasterConfig mc;
  mc.max_retries = 40;  // 400 ms budget: outlasts the 250 ms outage below
  Bench b(mc);
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.tau = {0.1, 0.1, 0.1, 0.1};
  b.to_device = [](const can_frame& f) { return (f.can_id & kAddressMask) != 0x11; };
  b.Run(10);  // 20 ms without J2 feedback: not yet
  EXPECT_EQ(b.master.phase(), MasterPhase::kRunning);
  b.Run(2);
  EXPECT_EQ(b.master.counters().feedback_timeouts, 1u);
  EXPECT_EQ(b.master.link(1), JointLink::kSwitch);
  EXPECT_EQ(b.master.phase(), MasterPhase::kEntering);
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  b.Run(113);  // 250 ms outage in all
  b.to_device = [](const can_frame&) { return true; };
  ASSERT_GT(b.RunUntilRunning(50), 0);
  EXPECT_EQ(b.emulator.mode(1), JointMode::kTorque);
  EXPECT_EQ(b.master.counters().handshake_failures, 0u);
}

// arm.state before the arm answers: zeros with their feedback bits clear, so no consumer takes q = 0 for the
// arm's angles (on the wall clock the arm came up 1.2 s after the driver, and the baseline NMPC planned from
// q = (0, 2π, 2π, 0) against a real (0, 3.8, 5.6, 0) for that long).
TEST(KinovaProtocol, ArmStateMarksAJointMeasuredOnlyOnceItHasAnswered) {
  Bench b;
  for (int j = 0; j < kNumJoints; ++j) b.q[static_cast<std::size_t>(j)] = 1.0 + j;
  b.Measure();
  ipc::ArmState state{};
  FillArmState(b.master, &state);
  EXPECT_EQ(state.feedback_mask, 0u);
  EXPECT_FALSE(ipc::ArmStateMeasured(state));
  EXPECT_EQ(state.q[1], 0.0f);  // the default, flagged as such

  // Only J1 answers at first: one bit, still not a measurement of the arm.
  b.to_master = [](const can_frame& f) { return (f.can_id & kAddressMask) == 0x10; };
  b.master.Start(b.t);
  b.Run(5);
  FillArmState(b.master, &state);
  EXPECT_EQ(state.feedback_mask, 0x1u);
  EXPECT_FALSE(ipc::ArmStateMeasured(state));

  b.to_master = [](const can_frame&) { return true; };
  ASSERT_GT(b.RunUntilRunning(), 0);
  FillArmState(b.master, &state);
  EXPECT_EQ(state.feedback_mask, ipc::kArmFeedbackComplete);
  EXPECT_TRUE(ipc::ArmStateMeasured(state));
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(state.q[j], static_cast<float>(b.master.joint(j).q)) << j;
    EXPECT_NEAR(state.q[j], 1.0 + j, 0.1) << j;  // the plant's angle (it drifts a little under the entry holds)
  }
  EXPECT_EQ(state.link_phase, static_cast<uint32_t>(MasterPhase::kRunning));
}

TEST(KinovaProtocol, AJointSilentBeyondTheRetryBudgetEndsFailedWhileTheOthersHold) {
  Bench b;  // defaults: 20 ms feedback timeout, 20 resends every 10 ms
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.to_device = [](const can_frame& f) { return (f.can_id & kAddressMask) != 0x11; };
  b.Run(150);
  EXPECT_EQ(b.master.link(1), JointLink::kFailed);
  EXPECT_EQ(b.master.phase(), MasterPhase::kFailed);
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
  for (int j : {0, 2, 3}) EXPECT_EQ(b.emulator.mode(j), JointMode::kTorque) << j;  // fed with holds, no trip
}

TEST(KinovaProtocol, HandshakeResendsThroughLostRepliesWithinTheRetryBudget) {
  Bench b;
  int acks_dropped = 0;
  b.to_master = [&](const can_frame& f) {
    const auto fn = static_cast<Function>((f.can_id & CAN_SFF_MASK) >> kFunctionShift);
    if ((fn == Function::kAck || fn == Function::kModeSwitchReply) && acks_dropped < 12) {
      ++acks_dropped;
      return false;
    }
    return true;
  };
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  EXPECT_EQ(acks_dropped, 12);
  EXPECT_GT(b.master.counters().handshake_resends, 0u);
  EXPECT_EQ(b.master.counters().handshake_failures, 0u);
}

TEST(KinovaProtocol, HandshakeGivesUpAfterMaxRetriesWhenAnActuatorNeverAnswers) {
  ArmCanMasterConfig mc;
  mc.max_retries = 3;
  mc.reply_timeout_ns = 10 * kMs;
  Bench b(mc);
  b.to_master = [](const can_frame& f) { return (f.can_id & kAddressMask) != 0x12; };  // J3 is silent
  b.master.Start(b.t);
  const int64_t start = b.t;
  while (b.master.phase() != MasterPhase::kFailed && b.t - start < 1000 * kMs) b.Tick();
  EXPECT_EQ(b.master.phase(), MasterPhase::kFailed);
  EXPECT_EQ(b.master.link(2), JointLink::kFailed);
  EXPECT_EQ(b.master.link(0), JointLink::kTorque);  // the others did enter, and hold
  // First send + 3 resends, each followed by a 10 ms wait: gives up 40 ms after the first configure frame.
  EXPECT_EQ(b.t - start, 40 * kMs + kPeriod);
  EXPECT_EQ(b.master.counters().handshake_resends, 3u);
  EXPECT_EQ(b.master.counters().handshake_failures, 1u);
  for (const Message& m : b.MasterFrames(Function::kTorqueCommand))
    EXPECT_EQ(m.torque_command.mode, CommandMode::kHold);
}

TEST(KinovaProtocol, EmulatorRefusesTorqueModeWithoutAPrimingCommand) {
  ActuatorEmulator e;
  e.SetMeasured(0, 1.0, 0.0, 0.0, 30.0);
  can_frame req;
  ASSERT_EQ(EncodeModeSwitchRequest(0x10, {RequestedMode::kTorque}, &req), CodecStatus::kOk);
  FrameBatch tx;
  e.Step(kPeriod, std::span<const can_frame>(&req, 1), &tx);
  ASSERT_EQ(tx.count, 1);
  Message reply = Decoded(tx.frames[0]);
  ASSERT_EQ(reply.function, Function::kModeSwitchReply);
  EXPECT_EQ(reply.mode_switch_reply.result, ModeSwitchResult::kRefused);
  EXPECT_EQ(e.mode(0), JointMode::kPosition);
  // With a hold command first (the priming), the same request is accepted: reply 0x101.
  can_frame frames[2];
  ASSERT_EQ(EncodeTorqueCommand(0x10, {1.0, 0.0, 1, CommandMode::kHold}, &frames[0]), CodecStatus::kOk);
  frames[1] = req;
  e.Step(2 * kPeriod, frames, &tx);
  bool accepted = false;
  for (const can_frame& f : tx.view()) {
    const Message m = Decoded(f);
    if (m.function == Function::kModeSwitchReply)
      accepted = m.mode_switch_reply.result == ModeSwitchResult::kNowTorque;
  }
  EXPECT_TRUE(accepted);
  EXPECT_EQ(e.mode(0), JointMode::kTorque);
}

TEST(KinovaProtocol, VelocityAboveTheConfiguredSpeedFractionRaisesAVelocityFault) {
  ArmCanMasterConfig mc;
  mc.speed_fraction = 0.5;  // fault above half of 0.6283 rad/s on J1–J3
  Bench b(mc);
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.tau = {5.0, 0.0, 0.0, 0.0};  // accelerates J1 (I = 0.1 kg·m², b = 1 N·m·s/rad) beyond 0.314 rad/s
  for (int i = 0; i < 100 && b.emulator.mode(0) != JointMode::kFault; ++i) b.Tick();
  EXPECT_EQ(b.emulator.fault(0), ErrorCode::kVelocity);
  b.Tick();
  EXPECT_EQ(b.master.joint(0).fault, ErrorCode::kVelocity);
}

TEST(KinovaProtocol, FingerTargetsReachTheEmulatorAtOneFifthOfTheCommandRate) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.finger_target = {0.8, 1.2, kNaN};  // finger 3: no command
  const uint64_t before = b.master.counters().finger_commands_sent;
  b.Run(500);
  EXPECT_EQ(b.master.counters().finger_commands_sent - before, 200u);  // 100 per finger in 1 s
  EXPECT_NEAR(b.emulator.FingerTarget(0), 0.8, kFingerPositionLsb);
  EXPECT_NEAR(b.emulator.FingerTarget(1), 1.2, kFingerPositionLsb);
  EXPECT_NEAR(b.emulator.FingerTarget(2), 0.2, 1e-12);  // unchanged: its measured position
  EXPECT_NEAR(b.master.finger(0).q, 0.2, kFingerPositionLsb);
  EXPECT_GT(b.master.finger(0).feedback_count, 90u);
  EXPECT_EQ(b.master.counters().finger_feedback_missing, 0u);
  b.input.finger_target = {5.0, -1.0, kNaN};  // out of range → clipped to [0, 1.51]
  b.Run(5);
  EXPECT_NEAR(b.emulator.FingerTarget(0), kFingerClosedRad, kFingerPositionLsb);
  EXPECT_NEAR(b.emulator.FingerTarget(1), kFingerOpenRad, kFingerPositionLsb);
}

TEST(KinovaProtocol, GarbageFramesAtTheMasterAreCountedAndChangeNoState) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.Run(3);
  const JointState before = b.master.joint(0);
  can_frame junk[4];
  std::memset(junk, 0xEE, sizeof(junk));
  junk[0].can_id = CanId(Function::kJointFeedback, 0x10);
  junk[0].can_dlc = 5;                                     // wrong DLC
  junk[1].can_id = CanId(Function::kTorqueCommand, 0x10);  // a command looping back to the master
  junk[1].can_dlc = 8;
  junk[2].can_id = 0x7FF;  // unknown id
  junk[2].can_dlc = 8;
  junk[3].can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  junk[3].can_dlc = 8;
  FrameBatch tx;
  b.master.Step(b.t + 1, b.input, junk, &tx);
  EXPECT_EQ(b.master.counters().frames_rejected, 4u);
  EXPECT_EQ(b.master.codec_stats().count(CodecStatus::kWrongDlc), 1u);
  EXPECT_EQ(b.master.codec_stats().count(CodecStatus::kWrongDirection), 1u);
  EXPECT_EQ(b.master.codec_stats().count(CodecStatus::kUnknownFunction), 1u);
  EXPECT_EQ(b.master.codec_stats().count(CodecStatus::kErrorFrame), 1u);
  EXPECT_EQ(b.master.joint(0).q, before.q);
  EXPECT_EQ(b.master.joint(0).feedback_count, before.feedback_count);
}

TEST(KinovaProtocol, MasterAndEmulatorStepsDoNotAllocate) {
  Bench b;
  b.master.Start(b.t);
  ASSERT_GT(b.RunUntilRunning(), 0);
  b.input.finger_target = {0.5, 0.5, 0.5};
  b.Run(10);  // warm up
  FrameBatch m_tx, e_tx, rx;
  rx = b.from_emulator;
  locomanip::test::AllocationGuard guard;
  for (int i = 0; i < 500; ++i) {
    b.t += kPeriod;
    b.input.stamp_ns = (i / 50) % 2 == 0 ? b.t : b.t - 100 * kMs;  // alternate fresh and stale input
    b.master.Step(b.t, b.input, rx.view(), &m_tx);
    b.emulator.Step(b.t, m_tx.view(), &e_tx);
    rx = e_tx;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(b.master.phase(), MasterPhase::kRunning);
}

TEST(KinovaProtocol, MasterConfigValidationNamesTheField) {
  ArmCanMasterConfig c;
  c.max_torque[3] = 40.0;  // not representable in the ±32.767 N·m command field
  try {
    ArmCanMaster m(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ArmCanMasterConfig.max_torque"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("joint 4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace locomanip::kinova
