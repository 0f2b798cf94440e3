// Every transition of the WBC's mode machine (wbc_mode_machine.hpp), driven directly: stand-up → tracking,
// plan-hold and back, settling without a plan and back, the safe stance on a lost estimate or arm, failed QPs
// (tracking → settling → with every foot down the safe stance; the settle's failures on the fallback),
// damping on a stale joint state, disarming, and the lifecycle.
#include <gtest/gtest.h>

#include <stdexcept>

#include "wbc/whole_body/wbc_mode_machine.hpp"

namespace locomanip::wbc {
namespace {

// Everything healthy: armed, fresh inputs, a fresh usable plan, the stand controller standing.
WbcModeInputs Healthy() {
  WbcModeInputs in;
  in.state_fresh = in.armed = in.arm_fresh = in.estimate_ok = true;
  in.plan_fresh = in.plan_usable = in.plan_steady = in.stance_reached = true;
  return in;
}

// A machine that has stood up and tracks (max_qp_failures = 3).
WbcModeMachine Tracking() {
  WbcModeMachine m;
  m.Configure(WbcModeConfig{3});
  m.Activate();
  m.Update(Healthy());  // waiting → standing-up (stand-up started this cycle: not yet standing)
  m.Update(Healthy());  // standing → tracking
  return m;
}

TEST(WbcModeMachine, StandsUpWhenArmedAndTracksOnceStandingWithAFreshPlan) {
  WbcModeMachine m;
  m.Configure(WbcModeConfig{});
  m.Activate();
  EXPECT_EQ(m.mode(), WbcMode::kWaiting);
  WbcModeInputs in = Healthy();
  const WbcModeActions first = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kStandingUp) << "a stand-up started this cycle has not reached its stance";
  EXPECT_TRUE(first.start_stand_up);
  in.plan_steady = false;  // at start-up a fresh plan is enough
  in.plan_fresh = false;   // standing, but no plan yet: stays with the stand controller
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kStandingUp);
  in.plan_fresh = true;
  in.arm_fresh = false;  // nor without a measured arm
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kStandingUp);
  in.arm_fresh = true;
  const WbcModeActions track = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
  EXPECT_TRUE(track.reset_swing);
  EXPECT_FALSE(track.start_stand_up);
}

TEST(WbcModeMachine, HoldsAStalePlanWhileUsableAndTracksAgainWhenItIsFresh) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.plan_fresh = false;
  m.Update(in);
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kPlanHold);
  EXPECT_EQ(m.counters().plan_hold_cycles, 2u);
  in.plan_fresh = true;
  const WbcModeActions a = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
  EXPECT_FALSE(a.reset_swing || a.start_stand_up || a.start_settle) << "the swings go on";
}

TEST(WbcModeMachine, SettlesWhenThePlanIsUnusableAndTracksAgainOnlyWithAllFeetDown) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.plan_fresh = in.plan_usable = false;
  const WbcModeActions a = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSettling);
  EXPECT_TRUE(a.start_settle);
  EXPECT_FALSE(a.start_stand_up) << "the QP settles, not the stand controller";
  EXPECT_EQ(m.counters().settle_entries, 1u);
  EXPECT_FALSE(m.Update(in).start_settle) << "one start per settle";
  EXPECT_EQ(m.mode(), WbcMode::kSettling);
  // The NMPC is back while a swing is still in progress: keep settling until every foot is down.
  in.plan_fresh = in.plan_usable = in.plan_steady = true;
  in.settle_complete = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSettling);
  // Every foot down, a fresh plan, but not yet a steady stream (a restarted NMPC's first solves): keep
  // settling.
  in.settle_complete = true;
  in.plan_steady = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSettling);
  in.plan_steady = true;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
  // Every foot down but no plan: the settled stand holds (no safe stance, no stand controller).
  in.plan_fresh = in.plan_usable = false;
  m.Update(in);
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(m.Update(in).start_stand_up);
  EXPECT_EQ(m.mode(), WbcMode::kSettling);
  EXPECT_EQ(m.counters().settle_entries, 2u);
  EXPECT_EQ(m.counters().safe_stance_entries, 0u);
}

TEST(WbcModeMachine, ALostEstimateOrArmGoesToTheSafeStanceFromTrackingOrSettling) {
  for (const bool settle_first : {false, true}) {
    for (const bool lose_estimate : {true, false}) {
      WbcModeMachine m = Tracking();
      WbcModeInputs in = Healthy();
      if (settle_first) {
        in.plan_fresh = in.plan_usable = false;
        m.Update(in);
        ASSERT_EQ(m.mode(), WbcMode::kSettling);
      }
      (lose_estimate ? in.estimate_ok : in.arm_fresh) = false;
      const WbcModeActions a = m.Update(in);
      EXPECT_EQ(m.mode(), WbcMode::kSafeStance) << settle_first << lose_estimate;
      EXPECT_TRUE(a.start_stand_up);
      EXPECT_TRUE(a.reset_swing);
      EXPECT_EQ(m.counters().safe_stance_entries, 1u);
    }
  }
}

TEST(WbcModeMachine, TheSafeStanceReturnsToTrackingAfterTheStanceIsReachedWithAFreshPlan) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.estimate_ok = false;
  m.Update(in);
  ASSERT_EQ(m.mode(), WbcMode::kSafeStance);
  in.estimate_ok = true;
  in.stance_reached = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSafeStance) << "not before the stance is reached";
  in.stance_reached = true;
  in.plan_fresh = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSafeStance) << "not without a fresh plan";
  in.plan_fresh = true;
  in.plan_steady = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSafeStance) << "not before the plans are steady again";
  in.plan_steady = true;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
}

TEST(WbcModeMachine, FailedQpsInARowWhileTrackingSettleAndASuccessResetsTheCount) {
  WbcModeMachine m = Tracking();
  EXPECT_FALSE(m.ReportQp(false).start_settle);
  EXPECT_FALSE(m.ReportQp(false).start_settle);
  EXPECT_EQ(m.qp_failures_in_row(), 2);
  EXPECT_FALSE(m.ReportQp(true).start_settle);
  EXPECT_EQ(m.qp_failures_in_row(), 0);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
  m.ReportQp(false);
  m.ReportQp(false);
  const WbcModeActions a = m.ReportQp(false);
  EXPECT_EQ(m.mode(), WbcMode::kSettling) << "mid-stride the QP's own settle, never the stand controller";
  EXPECT_TRUE(a.start_settle);
  EXPECT_FALSE(a.start_stand_up);
  EXPECT_FALSE(a.qp_fallback) << "the fallback answers the settle's failures, not tracking's";
  EXPECT_EQ(m.counters().qp_failures, 5u);
  EXPECT_EQ(m.counters().settle_entries, 1u);
  EXPECT_EQ(m.counters().safe_stance_entries, 0u);
}

TEST(WbcModeMachine, FailedSettleQpsUseTheFallbackAndGoToTheSafeStanceOnlyOnceTheSettleIsAtRest) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.plan_fresh = in.plan_usable = false;
  m.Update(in);
  ASSERT_EQ(m.mode(), WbcMode::kSettling);
  // Two feet still in swing, then every foot down but the trunk still braking: any number of failures keeps
  // settling, each cycle on the fallback.
  for (int i = 0; i < 50; ++i) {
    in.settle_complete = i >= 25;
    m.Update(in);
    const WbcModeActions a = m.ReportQp(false);
    EXPECT_TRUE(a.qp_fallback);
    EXPECT_FALSE(a.start_stand_up);
    EXPECT_EQ(m.mode(), WbcMode::kSettling);
  }
  EXPECT_EQ(m.counters().fallback_cycles, 50u);
  // At rest: the next failure past the bound hands the standing robot to the stand controller.
  in.settle_at_rest = true;
  m.Update(in);
  const WbcModeActions a = m.ReportQp(false);
  EXPECT_TRUE(a.qp_fallback);
  EXPECT_TRUE(a.start_stand_up);
  EXPECT_EQ(m.mode(), WbcMode::kSafeStance);
  EXPECT_EQ(m.counters().safe_stance_entries, 1u);
  // Outside a QP mode a report changes nothing.
  EXPECT_FALSE(m.ReportQp(false).start_stand_up);
  EXPECT_EQ(m.counters().qp_failures, 51u);
}

TEST(WbcModeMachine, ASettleWhoseLastQpFailedDoesNotHandBackToTracking) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.plan_fresh = in.plan_usable = false;
  m.Update(in);
  m.ReportQp(false);  // one failure, every foot down, the plans steady again
  in = Healthy();
  in.settle_complete = true;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kSettling) << "tracking would meet the failing QP at once";
  EXPECT_FALSE(m.ReportQp(true).qp_fallback);
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kTracking);
}

TEST(WbcModeMachine, AStaleJointStateDampsAndTheStandUpStartsAgainWhenItReturns) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.state_fresh = false;
  m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kDamping);
  in.state_fresh = true;
  const WbcModeActions a = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kStandingUp);
  EXPECT_TRUE(a.start_stand_up);
}

TEST(WbcModeMachine, DisarmingWaitsAndResetsTheStandAndTheSwings) {
  WbcModeMachine m = Tracking();
  WbcModeInputs in = Healthy();
  in.armed = false;
  const WbcModeActions a = m.Update(in);
  EXPECT_EQ(m.mode(), WbcMode::kWaiting);
  EXPECT_TRUE(a.reset_stand);
  EXPECT_TRUE(a.reset_swing);
  EXPECT_FALSE(a.start_stand_up);
}

TEST(WbcModeMachine, LifecycleConfigureActivateDeactivate) {
  WbcModeMachine m;
  EXPECT_THROW(m.Configure(WbcModeConfig{0}), std::invalid_argument);
  m.Activate();  // not configured: stays inactive
  EXPECT_FALSE(m.active());
  m.Update(Healthy());
  EXPECT_EQ(m.mode(), WbcMode::kWaiting);
  m.Configure(WbcModeConfig{});
  m.Activate();
  EXPECT_TRUE(m.active());
  m.Update(Healthy());
  EXPECT_EQ(m.mode(), WbcMode::kStandingUp);
  m.Deactivate();
  EXPECT_FALSE(m.active());
  EXPECT_FALSE(m.Update(Healthy()).start_stand_up);
  EXPECT_EQ(m.mode(), WbcMode::kWaiting);
  EXPECT_STREQ(ToString(WbcMode::kSettling), "settling");
}

}  // namespace
}  // namespace locomanip::wbc
