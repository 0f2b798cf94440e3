// Claims about one cycle of the WBC process (wbc/whole_body/wbc_cycle.hpp), driven directly with the inputs
// the process would have read: a stale go2.state damps the legs and holds the arm; armed with a fresh state,
// the stand controller stands the robot up; an arm state whose joints have not all answered counts as stale;
// invalid plans are counted and never tracked; the gripper reference becomes the finger target and stays when
// the reference goes stale; a cycle without a plan allocates nothing (the QP's own tests cover its path).
// (The mode machine's transitions have their own tests, wbc_mode_machine_test.cpp; tracking a real plan is
// the closed-loop tests' and `locomanip run`'s.)
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_guard.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/robot.hpp"
#include "wbc/whole_body/wbc_cycle.hpp"

namespace locomanip::wbc {
namespace {

constexpr int64_t kPeriod = 2'000'000;  // 500 Hz

class WbcCycleTest : public ::testing::Test {
 protected:
  WbcCycleTest() {
    const auto description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
    const mpc::NmpcRobot robot = mpc::MakeNmpcRobot(description);
    const mpc::NmpcConfig nmpc = mpc::LoadNmpcConfig(mpc::DefaultNmpcConfigPath());
    WbcCycleConfig config;
    config.qp.friction = nmpc.friction_coefficient;
    config.qp.fz_max = nmpc.max_normal_force;
    cycle_ = std::make_unique<WbcCycle>(description, mpc::GaitSchedule(nmpc.gait),
                                        robot.srb_parameters.p_TC_T, robot.foot_radius, config, kPeriod);
    cycle_->Activate();
  }

  // A fresh go2.state and a measured arm, armed by the supervisor.
  void FreshAndArmed() {
    WbcCycleInputs& in = cycle_->inputs();
    in.state_freshness = ipc::Freshness::kFresh;
    in.arm_freshness = ipc::Freshness::kFresh;
    in.arm.feedback_mask = ipc::kArmFeedbackComplete;
    in.armed = true;
  }

  std::unique_ptr<WbcCycle> cycle_;
  int64_t now_ = 10'000'000'000;
};

TEST_F(WbcCycleTest, AStaleGo2StateDampsTheLegsAndHoldsTheArm) {
  cycle_->inputs().state_freshness = ipc::Freshness::kStale;
  cycle_->inputs().armed = true;
  const WbcCycleOutput& r = cycle_->Step(now_);
  EXPECT_EQ(r.mode, WbcMode::kDamping);
  EXPECT_EQ(r.legs.mode, ipc::LegCommandMode::kDamping);
  EXPECT_EQ(r.arm.mode, ipc::ArmCommandMode::kHold);
  EXPECT_STREQ(r.status_text, "damping: go2.state stale");
  EXPECT_EQ(cycle_->counters().qp_solves, 0u);
}

TEST_F(WbcCycleTest, ADampingOfOneCycleIsLoggedAsAModeChangeAndSoIsTheStandUpAfterIt) {
  // Seen on the wall clock (2026-12-24): the stack log showed tracking → standing-up mid-trot, and the one
  // damping cycle between them, the cause, was not logged.
  FreshAndArmed();
  EXPECT_TRUE(cycle_->Step(now_).mode_changed);  // standing-up
  cycle_->inputs().state_freshness = ipc::Freshness::kStale;
  const WbcCycleOutput& damping = cycle_->Step(now_ + kPeriod);
  EXPECT_EQ(damping.mode, WbcMode::kDamping);
  EXPECT_TRUE(damping.mode_changed);
  EXPECT_FALSE(cycle_->Step(now_ + 2 * kPeriod).mode_changed) << "still damping: logged once";
  cycle_->inputs().state_freshness = ipc::Freshness::kFresh;
  const WbcCycleOutput& back = cycle_->Step(now_ + 3 * kPeriod);
  EXPECT_EQ(back.mode, WbcMode::kStandingUp);
  EXPECT_TRUE(back.mode_changed);
}

TEST_F(WbcCycleTest, ArmedWithAFreshStateTheStandControllerStandsTheRobotUpAndTheQpStaysOff) {
  FreshAndArmed();
  const WbcCycleOutput& first = cycle_->Step(now_);
  EXPECT_EQ(first.mode, WbcMode::kStandingUp);
  EXPECT_TRUE(first.mode_changed);
  EXPECT_EQ(first.legs.mode, ipc::LegCommandMode::kActive);
  float kp = 0;
  for (float k : first.legs.kp) kp = std::max(kp, k);
  EXPECT_GT(kp, 0.0f) << "the stand controller commands joint stiffness";
  EXPECT_EQ(first.arm.mode, ipc::ArmCommandMode::kHold);
  const WbcCycleOutput& second = cycle_->Step(now_ + kPeriod);
  EXPECT_FALSE(second.mode_changed);
  EXPECT_EQ(cycle_->counters().qp_solves, 0u) << "no plan: the QP never ran";
  EXPECT_DOUBLE_EQ(second.plan_age_ms, -1.0);
}

TEST_F(WbcCycleTest, AnArmStateWhoseJointsHaveNotAllAnsweredCountsAsStale) {
  FreshAndArmed();
  cycle_->inputs().arm.feedback_mask = 0x7;  // joint 4 silent
  EXPECT_EQ(cycle_->Step(now_).arm_freshness, ipc::Freshness::kStale);
  cycle_->inputs().arm.feedback_mask = ipc::kArmFeedbackComplete;
  EXPECT_EQ(cycle_->Step(now_ + kPeriod).arm_freshness, ipc::Freshness::kFresh);
}

TEST_F(WbcCycleTest, InvalidPlansAreCountedOnceEachAndNeverTracked) {
  FreshAndArmed();
  ipc::NmpcPlan* plan = cycle_->plan_buffer();
  plan->valid = 0;
  plan->header.seq = 1;
  plan->state_stamp_ns = now_;
  cycle_->inputs().plan_freshness = ipc::Freshness::kFresh;
  cycle_->Step(now_);
  cycle_->Step(now_ + kPeriod);  // the same plan again: not counted twice
  EXPECT_EQ(cycle_->counters().invalid_plans, 1u);
  plan->header.seq = 2;
  cycle_->Step(now_ + 2 * kPeriod);
  EXPECT_EQ(cycle_->counters().invalid_plans, 2u);
  EXPECT_EQ(cycle_->mode(), WbcMode::kStandingUp);
  EXPECT_EQ(cycle_->counters().qp_solves, 0u);
  EXPECT_DOUBLE_EQ(cycle_->Step(now_ + 3 * kPeriod).plan_age_ms, -1.0) << "an invalid plan is no plan";
}

TEST_F(WbcCycleTest, TheGripperReferenceIsTheFingerTargetAndStaysWhenTheReferenceGoesStale) {
  FreshAndArmed();
  const WbcCycleOutput& before = cycle_->Step(now_);
  for (float f : before.arm.finger_target) EXPECT_TRUE(std::isnan(f)) << "no reference yet: no finger target";
  cycle_->inputs().reference.gripper = 0.5;
  cycle_->inputs().reference_freshness = ipc::Freshness::kFresh;
  for (float f : cycle_->Step(now_ + kPeriod).arm.finger_target) EXPECT_FLOAT_EQ(f, 0.5f * 1.51f);
  cycle_->inputs().reference.gripper = 2.0;  // clamped to closed
  for (float f : cycle_->Step(now_ + 2 * kPeriod).arm.finger_target) EXPECT_FLOAT_EQ(f, 1.51f);
  cycle_->inputs().reference.gripper = 0.0;
  cycle_->inputs().reference_freshness = ipc::Freshness::kStale;
  for (float f : cycle_->Step(now_ + 3 * kPeriod).arm.finger_target) EXPECT_FLOAT_EQ(f, 1.51f);
}

TEST_F(WbcCycleTest, ACycleWithoutAPlanAllocatesNothing) {
  FreshAndArmed();
  cycle_->Step(now_);  // the first cycle of a mode is not special, but keep set-up effects out
  test::AllocationGuard guard;
  for (int k = 1; k <= 100; ++k) cycle_->Step(now_ + k * kPeriod);
  cycle_->inputs().state_freshness = ipc::Freshness::kStale;
  cycle_->Step(now_ + 101 * kPeriod);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::wbc
