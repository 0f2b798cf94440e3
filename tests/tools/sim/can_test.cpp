// Claims at the arm's CAN level, against the real locomanip-sim process over the stand-in datagram CAN link (the
// same can_frame bytes SocketCAN carries; no AF_CAN in this kernel): an ArmCanMaster in this test completes the
// torque-mode handshake with the simulated actuators; a torque on joint 1 turns the arm; 200 ms without commands puts
// every actuator into safe hold (the emulator's watchdog), which the master then sees.
#include <gtest/gtest.h>

#include "drivers/kinova/arm_master.hpp"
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
  master.Start(now);
  MasterPhase phase = MasterPhase::kIdle;
  for (int i = 0; i < 5000 && phase != MasterPhase::kRunning; ++i) {
    runtime::WallClock().WaitUntil(now += 2'000'000);
    phase = step(now);
    if (phase == MasterPhase::kFailed) master.Start(now);  // the simulator was not up yet: try again
  }
  ASSERT_EQ(phase, MasterPhase::kRunning) << sim.output();

  // Hold joints 2–4 with a PD on the feedback (gravity), push joint 1 (vertical axis) with 3 N·m.
  std::array<double, 4> q0{};
  for (int j = 0; j < 4; ++j) q0[static_cast<std::size_t>(j)] = master.joint(j).q;
  for (int i = 0; i < 300; ++i) {  // 0.6 s
    runtime::WallClock().WaitUntil(now += 2'000'000);
    input.tau[0] = 3.0;
    for (int j = 1; j < 4; ++j) {
      const auto& js = master.joint(j);
      input.tau[static_cast<std::size_t>(j)] = (j == 3 ? 30.0 : 300.0) * (q0[static_cast<std::size_t>(j)] - js.q) -
                                               (j == 3 ? 1.0 : 15.0) * js.dq;
    }
    step(now);
  }
  const double turned = master.joint(0).q - q0[0];
  EXPECT_GT(turned, 0.03);  // 3 N·m on ≈ 4 kg·m² of armature: about 0.14 rad in 0.6 s if nothing else resists
  // Still in torque mode, unless a scheduling hiccup longer than the actuators' 200 ms watchdog (wall clock, a
  // loaded VM) made a joint drop out, after which the master re-enters it: also correct, and counted.
  if (master.counters().actuator_dropouts == 0) {
    EXPECT_EQ(master.phase(), MasterPhase::kRunning);
  }

  // Silence: 400 ms without a single frame. Then one exchange shows the actuators' own state.
  now += 400'000'000;
  runtime::WallClock().WaitUntil(now);
  bool saw_safe_hold = false;
  for (int i = 0; i < 10 && !saw_safe_hold; ++i) {
    runtime::WallClock().WaitUntil(now += 2'000'000);
    step(now);
    for (int j = 0; j < 4; ++j) saw_safe_hold |= master.joint(j).mode == JointMode::kSafeHold;
    saw_safe_hold |= master.counters().actuator_dropouts > 0;
  }
  EXPECT_TRUE(saw_safe_hold);
  EXPECT_EQ(sim.Stop(), 0) << sim.output();
  const auto s = test::ReadSummary(summary);
  EXPECT_EQ(Num(s, "arm_watchdog_trips"), 4);
  EXPECT_GE(Num(s, "arm_mode_switches"), 4);
  EXPECT_EQ(Num(s, "can_frames_rejected"), 0);
}

}  // namespace
}  // namespace locomanip::sim
