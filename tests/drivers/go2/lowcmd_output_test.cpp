// Claims about what the Go2 driver sends to the motors (drivers/go2/lowcmd_output.hpp), decided directly: a
// fresh active command passes clamped to the motors' limits; a stale, safe-mode or non-finite command, or a
// gate that does not pass, gives the driver's damping; another commander on the domain overrides pass and
// settle alike; the settle starts from the measured joints and is restarted from wherever they are after any
// other reason; no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "alloc_guard.hpp"
#include "drivers/go2/lowcmd_output.hpp"

namespace locomanip::go2 {
namespace {

using drivers::GateReason;

constexpr int64_t kNow = 5'000'000'000;

class LowCmdOutputTest : public ::testing::Test {
 protected:
  LowCmdOutputTest() : output_(LowCmdOutputConfig{}) {
    command_.mode = ipc::LegCommandMode::kActive;
    for (int i = 0; i < ipc::kLegJoints; ++i) {
      command_.q[i] = 0.1f * static_cast<float>(i);
      command_.dq[i] = 0.5f;
      command_.kp[i] = 20.f;
      command_.kd[i] = 1.f;
      command_.tau[i] = 5.f;
      measured_[i].q = 0.3f;
    }
  }
  GateReason Decide(GateReason gate, ipc::Freshness fresh = ipc::Freshness::kFresh, uint32_t foreign = 0,
                    int64_t now = kNow) {
    return output_.Decide(now, gate, fresh, command_, foreign, measured_, &cmd_);
  }
  bool Damping() const {
    for (std::size_t i = 0; i < kLegMotors; ++i) {
      const MotorCmdImage& m = cmd_.motor_cmd[i];
      if (m.kp != 0.f || m.q != kPosStopF || m.tau != 0.f || m.kd != 2.0f) return false;
    }
    return true;
  }

  LowCmdOutput output_;
  ipc::Go2Command command_{};
  MotorStateImage measured_[kLegMotors]{};
  LowCmdImage cmd_{};
};

TEST_F(LowCmdOutputTest, AFreshActiveCommandPassesClampedToTheMotorsLimits) {
  command_.tau[2] = 100.f;   // a calf: 45.43 N·m
  command_.tau[0] = -100.f;  // a hip: 23.7 N·m
  command_.kp[1] = 1000.f;
  command_.kd[1] = -3.f;
  EXPECT_EQ(Decide(GateReason::kPass), GateReason::kPass);
  EXPECT_FLOAT_EQ(cmd_.motor_cmd[2].tau, 45.43f);
  EXPECT_FLOAT_EQ(cmd_.motor_cmd[0].tau, -23.7f);
  EXPECT_FLOAT_EQ(cmd_.motor_cmd[1].kp, kMaxKp);
  EXPECT_FLOAT_EQ(cmd_.motor_cmd[1].kd, 0.f);
  EXPECT_FLOAT_EQ(cmd_.motor_cmd[5].q, 0.5f);
  EXPECT_EQ(cmd_.motor_cmd[5].mode, kMotorModeServo);
  EXPECT_EQ(output_.damping_cycles(), 0u);
}

TEST_F(LowCmdOutputTest, AStaleSafeOrNonFiniteCommandOrAClosedGateDamps) {
  EXPECT_EQ(Decide(GateReason::kPass, ipc::Freshness::kStale), GateReason::kCommandStale);
  EXPECT_TRUE(Damping());
  command_.mode = ipc::LegCommandMode::kDamping;
  EXPECT_EQ(Decide(GateReason::kPass), GateReason::kCommandSafe);
  EXPECT_TRUE(Damping());
  command_.mode = ipc::LegCommandMode::kActive;
  command_.tau[11] = std::numeric_limits<float>::quiet_NaN();  // the last joint: the others were copied first
  EXPECT_EQ(Decide(GateReason::kPass), GateReason::kCommandInvalid);
  EXPECT_TRUE(Damping());
  command_.tau[11] = 1.f;
  for (GateReason r : {GateReason::kNotArmed, GateReason::kSupervisorStale, GateReason::kEStop}) {
    EXPECT_EQ(Decide(r), r);
    EXPECT_TRUE(Damping()) << drivers::ToString(r);
  }
  EXPECT_EQ(output_.damping_cycles(), 6u);
}

TEST_F(LowCmdOutputTest, AnotherCommanderOverridesPassAndSettle) {
  EXPECT_EQ(Decide(GateReason::kPass, ipc::Freshness::kFresh, 1), GateReason::kForeignCommander);
  EXPECT_TRUE(Damping());
  EXPECT_EQ(Decide(GateReason::kSettle, ipc::Freshness::kFresh, 2), GateReason::kForeignCommander);
  EXPECT_TRUE(Damping());
}

TEST_F(LowCmdOutputTest, TheSettleStartsFromTheMeasuredJointsAndRestartsAfterAnyOtherReason) {
  EXPECT_EQ(Decide(GateReason::kSettle), GateReason::kSettle);
  for (std::size_t i = 0; i < kLegMotors; ++i) {
    const MotorCmdImage& m = cmd_.motor_cmd[i];
    EXPECT_FLOAT_EQ(m.q, 0.3f);  // the first target is where the legs are
    EXPECT_FLOAT_EQ(m.kp, 80.f);
    EXPECT_FLOAT_EQ(m.tau, 0.f);
  }
  Decide(GateReason::kSettle, ipc::Freshness::kFresh, 0,
         kNow + 2'000'000'000);  // beyond its 1 s: the rest pose
  const SettleConfig rest;
  for (std::size_t i = 0; i < kLegMotors; ++i) EXPECT_FLOAT_EQ(cmd_.motor_cmd[i].q, rest.q_rest[i]);
  Decide(GateReason::kNotArmed);
  for (auto& m : measured_) m.q = -0.2f;
  Decide(GateReason::kSettle, ipc::Freshness::kFresh, 0, kNow + 3'000'000'000);
  for (std::size_t i = 0; i < kLegMotors; ++i)
    EXPECT_FLOAT_EQ(cmd_.motor_cmd[i].q, -0.2f) << "a new settle starts where the legs are";
}

TEST_F(LowCmdOutputTest, DecidingAllocatesNothing) {
  test::AllocationGuard guard;
  for (GateReason r : {GateReason::kPass, GateReason::kSettle, GateReason::kNotArmed, GateReason::kEStop})
    Decide(r);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::go2
