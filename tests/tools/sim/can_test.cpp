// Claims at the arm's CAN level, against the real locomanip-sim process over the stand-in datagram CAN link (the
// same can_frame bytes SocketCAN carries; no AF_CAN in this kernel): an ArmCanMaster in this test completes the
// torque-mode handshake with the simulated actuators; a torque on joint 1 turns the arm; 200 ms without commands puts
// every actuator into safe hold (the emulator's watchdog), which the master then sees.
#include <gtest/gtest.h>

#include "drivers/kinova/arm_master.hpp"
#include "drivers/kinova/codec.hpp"
#include "drivers/kinova/datagram_transport.hpp"
#include "sim_test_support.hpp"

namespace locomanip::sim {
namespace {

using namespace kinova;
using test::Num;

void Drain(DatagramCanTransport& link, FrameBatch* rx) {
  rx->Clear();
  can_frame f;
  while (rx->count < FrameBatch::kCapacity && link.Receive(&f, std::chrono::nanoseconds(0)) == TransportStatus::kOk)
    rx->Push(f);
}

// On the wall clock either process may be descheduled for hundreds of ms under load (platform.md), longer
// than the actuators' 200 ms watchdog, so every step below runs until its outcome (a hang bound, never a
// timing claim), and the re-entries such a stall causes are accepted and counted. The exact timings are
// protocol_sim_test's.
TEST(SimCan, HandshakeCompletesTorqueTurnsJoint1AndSilenceTripsSafeHold) {
  test::TestStack stack("can");
  const std::string link_name = stack.name();
  const std::string scenario =
      test::WriteTempFile("hung_can.yaml", "name: hung\nbase: fixed\ninitial: {base_position_m: [0, 0, 0.6]}\n");
  const std::string summary = test::TestDir() + "/sim_can_summary.json";
  test::SimProcess sim({"--stack", stack.name(), "--clock", "wall", "--dds-domain", "88", "--can-link", link_name,
                        "--scenario", scenario, "--duration", "0", "--summary-json", summary, "--quiet"},
                       "sim_can");
  DatagramCanTransport link = DatagramCanTransport::Open(DatagramCanConfig::ForLink(link_name, LinkEnd::kMaster));
  ArmCanMaster master;
  FrameBatch rx, tx;
  ArmInput input;
  auto step = [&](int64_t now) {
    Drain(link, &rx);
    input.stamp_ns = now;
    const MasterPhase phase = master.Step(now, input, rx.view(), &tx);
    for (const can_frame& f : tx.view()) link.Send(f);
    return phase;
  };
  // The simulator may still be starting: its socket appears when it has built the scene.
  int64_t now = runtime::MonotonicNowNs();
  const int64_t give_up = now + 120'000'000'000;  // a hang bound for the whole test
  master.Start(now);
  MasterPhase phase = MasterPhase::kIdle;
  int restarts = 0;
  while (phase != MasterPhase::kRunning && runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(now += 2'000'000);
    phase = step(now);
    if (phase == MasterPhase::kFailed) {  // the simulator was not up yet: try again
      master.Start(now);
      ++restarts;
    }
  }
  ASSERT_EQ(phase, MasterPhase::kRunning) << sim.output();

  // Hold joints 2–4 with a PD on the feedback (gravity), push joint 1 (vertical axis) with 3 N·m until it has
  // turned 0.03 rad (about 0.14 rad in 0.6 s if nothing else resists; while the master re-enters a joint
  // after a stall it sends holds instead, so only the eventual turn is claimed).
  std::array<double, 4> q0{};
  for (int j = 0; j < 4; ++j) q0[static_cast<std::size_t>(j)] = master.joint(j).q;
  int torque_steps = 0;
  while (master.joint(0).q - q0[0] <= 0.03 && runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(now += 2'000'000);
    input.tau[0] = 3.0;
    for (int j = 1; j < 4; ++j) {
      const auto& js = master.joint(j);
      input.tau[static_cast<std::size_t>(j)] = (j == 3 ? 30.0 : 300.0) * (q0[static_cast<std::size_t>(j)] - js.q) -
                                               (j == 3 ? 1.0 : 15.0) * js.dq;
    }
    step(now);
    ++torque_steps;
  }
  const double turned = master.joint(0).q - q0[0];
  EXPECT_GT(turned, 0.03);
  // Still in torque mode, unless a stall longer than the actuators' 200 ms watchdog (a dropout) or than the
  // master's 20 ms feedback bound (a feedback timeout) made it re-enter a joint: also correct, and counted.
  const MasterCounters& c = master.counters();
  if (c.actuator_dropouts == 0 && c.feedback_timeouts == 0) {
    EXPECT_EQ(master.phase(), MasterPhase::kRunning);
  }

  // Silence: no command any more. The watchdog counts 200 ms from when the actuator *processed* the last
  // command, which a stalled simulator does late, so the actuators' state is asked for (get feedback: it does
  // not feed the watchdog) round after round until every joint reports safe hold. A round ends with a get
  // feedback to finger 0, whose reply is the round's only finger frame (no finger command was ever sent), so
  // the joint frames before it are this round's answers or older ones.
  std::array<JointMode, 4> mode{};
  int rounds = 0;
  uint64_t finger_frames = 0;
  bool all_safe_hold = false;
  runtime::WallClock().WaitUntil(runtime::MonotonicNowNs() + 400'000'000);
  while (!all_safe_hold && runtime::MonotonicNowNs() < give_up) {
    ++rounds;
    for (uint8_t a : kJointAddress) {
      can_frame f;
      ASSERT_EQ(EncodeGetFeedback(a, &f), CodecStatus::kOk);
      link.Send(f);
    }
    can_frame marker;
    ASSERT_EQ(EncodeGetFeedback(kFingerAddress[0], &marker), CodecStatus::kOk);
    link.Send(marker);
    const int64_t round_give_up = runtime::MonotonicNowNs() + 2'000'000'000;
    while (finger_frames < static_cast<uint64_t>(rounds) && runtime::MonotonicNowNs() < round_give_up) {
      can_frame f;
      if (link.Receive(&f, std::chrono::milliseconds(10)) != TransportStatus::kOk) continue;
      Message m;
      if (Decode(f, Receiver::kMaster, &m) != CodecStatus::kOk) continue;
      if (m.function == Function::kJointFeedback)
        mode[static_cast<std::size_t>(JointIndex(m.address))] = m.joint_feedback.mode;
      if (m.function == Function::kFingerFeedback) ++finger_frames;
    }
    all_safe_hold = true;
    for (JointMode jm : mode) all_safe_hold = all_safe_hold && jm == JointMode::kSafeHold;
    if (!all_safe_hold) runtime::WallClock().WaitUntil(runtime::MonotonicNowNs() + 50'000'000);
  }
  EXPECT_TRUE(all_safe_hold) << "after " << rounds << " rounds";
  EXPECT_EQ(sim.Stop(), 0) << sim.output();
  const auto s = test::ReadSummary(summary);
  std::printf(
      "[ stats    ] joint 1 turned %.3f rad in %d steps; feedback timeouts %llu, actuator dropouts %llu; "
      "handshake restarts %d; safe hold after %d round(s); watchdog trips %.0f, mode switches %.0f\n",
      turned, torque_steps, static_cast<unsigned long long>(c.feedback_timeouts),
      static_cast<unsigned long long>(c.actuator_dropouts), restarts, rounds, Num(s, "arm_watchdog_trips"),
      Num(s, "arm_mode_switches"));
  // Safe hold is entered only by the watchdog: every joint tripped at least once, and at most once per entry
  // into torque mode; without a re-entry (and a single handshake) each joint entered torque mode once:
  // exactly 4 trips.
  EXPECT_GE(Num(s, "arm_watchdog_trips"), 4);
  EXPECT_LE(Num(s, "arm_watchdog_trips"), Num(s, "arm_mode_switches"));
  if (c.actuator_dropouts == 0 && c.feedback_timeouts == 0 && restarts == 0) {
    EXPECT_EQ(Num(s, "arm_watchdog_trips"), 4);
  }
  EXPECT_GE(Num(s, "arm_mode_switches"), 4);
  EXPECT_EQ(Num(s, "can_frames_rejected"), 0);
}

}  // namespace
}  // namespace locomanip::sim
