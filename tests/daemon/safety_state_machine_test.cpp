#include "daemon/supervisor/safety_state_machine.hpp"

#include <gtest/gtest.h>

namespace locomanip::daemon {
namespace {

using ipc::OperatorCommand;
using ipc::SafetyMode;

TEST(SafetyStateMachine, StartsInStartingAndReachesStandbyWhenAllProcessesRun) {
  SafetyStateMachine sm({});
  EXPECT_EQ(sm.mode(), SafetyMode::kStarting);
  sm.OnStartupComplete(10);
  EXPECT_EQ(sm.mode(), SafetyMode::kStandby);
}

TEST(SafetyStateMachine, AutoArmGoesToArmedThenRunningAfterTheSettleTime) {
  SafetyStateMachine sm({.auto_arm = true, .arm_to_run_ns = 100, .rearm_after_fault = false});
  sm.OnStartupComplete(0);
  EXPECT_EQ(sm.mode(), SafetyMode::kArmed);
  sm.OnTick(50, false);
  EXPECT_EQ(sm.mode(), SafetyMode::kArmed);
  sm.OnTick(100, false);
  EXPECT_EQ(sm.mode(), SafetyMode::kRunning);
}

// A critical preflight finding (daemon/preflight/criticality.hpp) is no fault: nothing damps, but neither
// auto_arm nor an operator arms while it stands, and the refusal names it.
TEST(SafetyStateMachine, AnArmBlockerRefusesArmingWithItsReasonUntilItIsGone) {
  SafetyStateMachine sm({.auto_arm = true, .arm_to_run_ns = 100, .rearm_after_fault = false});
  sm.SetArmBlocker("preflight rt.rtprio: RLIMIT_RTPRIO is 0");
  sm.OnStartupComplete(0);
  EXPECT_EQ(sm.mode(), SafetyMode::kStandby) << "auto_arm armed past a critical finding";
  EXPECT_EQ(sm.reason(), "all processes running; arming refused: preflight rt.rtprio: RLIMIT_RTPRIO is 0");
  const RequestResult r = sm.OnRequest(1, OperatorCommand::kArm, false, "");
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.message, "cannot arm: preflight rt.rtprio: RLIMIT_RTPRIO is 0");
  EXPECT_EQ(sm.mode(), SafetyMode::kStandby);
  sm.SetArmBlocker("");
  EXPECT_TRUE(sm.OnRequest(2, OperatorCommand::kArm, false, "").accepted);
  EXPECT_EQ(sm.mode(), SafetyMode::kArmed);
}

TEST(SafetyStateMachine, FaultIsPublishedThenDampsAndKeepsTheRootCause) {
  SafetyStateMachine sm({});
  sm.OnStartupComplete(0);
  sm.OnRequest(1, OperatorCommand::kArm, false, "");
  sm.OnFault(2, "wbc is hung");
  EXPECT_EQ(sm.mode(), SafetyMode::kFault);
  EXPECT_EQ(sm.reason(), "wbc is hung");
  sm.OnTick(3, true);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  sm.OnFault(4, "a consequence");
  EXPECT_EQ(sm.reason(), "wbc is hung");
  sm.OnTick(5, false);  // no re-arm without rearm_after_fault
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
}

TEST(SafetyStateMachine, ClearIsRefusedWhileTheCauseIsPresentAndAcceptedAfter) {
  SafetyStateMachine sm({});
  sm.OnStartupComplete(0);
  sm.OnFault(1, "go2-driver died");
  sm.OnTick(2, true);
  auto r = sm.OnRequest(3, OperatorCommand::kClear, true, "go2-driver is dead");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.message.find("go2-driver is dead"), std::string::npos);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  r = sm.OnRequest(4, OperatorCommand::kClear, false, "");
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(sm.mode(), SafetyMode::kStandby);
}

TEST(SafetyStateMachine, ArmIsRefusedFromDampingWithTheReason) {
  SafetyStateMachine sm({});
  sm.OnStartupComplete(0);
  sm.OnRequest(1, OperatorCommand::kDamp, false, "");
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  auto r = sm.OnRequest(2, OperatorCommand::kArm, false, "");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.message.find("clear the fault first"), std::string::npos) << r.message;
}

TEST(SafetyStateMachine, DampWorksFromEveryModeAndDisarmReturnsToStandby) {
  for (int start = 0; start < 4; ++start) {
    SafetyStateMachine sm({.auto_arm = false, .arm_to_run_ns = 0, .rearm_after_fault = false});
    if (start >= 1) sm.OnStartupComplete(0);
    if (start >= 2) sm.OnRequest(0, OperatorCommand::kArm, false, "");
    if (start >= 3) sm.OnTick(1, false);
    EXPECT_TRUE(sm.OnRequest(2, OperatorCommand::kDamp, false, "").accepted);
    EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  }
  SafetyStateMachine sm({});
  sm.OnStartupComplete(0);
  sm.OnRequest(0, OperatorCommand::kArm, false, "");
  EXPECT_TRUE(sm.OnRequest(1, OperatorCommand::kDisarm, false, "").accepted);
  EXPECT_EQ(sm.mode(), SafetyMode::kStandby);
}

TEST(SafetyStateMachine, RearmAfterFaultLeavesDampingOnlyOnceTheCauseIsGone) {
  SafetyStateMachine sm({.auto_arm = true, .arm_to_run_ns = 0, .rearm_after_fault = true});
  sm.OnStartupComplete(0);
  sm.OnFault(1, "x");
  sm.OnTick(2, true);
  sm.OnTick(3, true);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  sm.OnTick(4, false);
  EXPECT_EQ(sm.mode(), SafetyMode::kArmed);
}

// Settle, then damp: a fault that leaves the leg chain working, from RUNNING, passes SETTLING for settle_ns.
SafetyStateMachine RunningWithSettle(int64_t settle_ns) {
  SafetyStateMachine sm(
      {.auto_arm = true, .arm_to_run_ns = 0, .rearm_after_fault = false, .settle_ns = settle_ns});
  sm.OnStartupComplete(0);
  sm.OnTick(1, false);
  EXPECT_EQ(sm.mode(), SafetyMode::kRunning);
  return sm;
}

TEST(SafetyStateMachine, ASettleFaultFromRunningSettlesThenDamps) {
  SafetyStateMachine sm = RunningWithSettle(1000);
  sm.OnFault(10, "estimator died", FaultResponse::kSettle);
  EXPECT_EQ(sm.mode(), SafetyMode::kFault);  // published once, so the reason is recorded
  sm.OnTick(11, true);
  EXPECT_EQ(sm.mode(), SafetyMode::kSettling);
  EXPECT_EQ(sm.reason(), "estimator died");
  sm.OnTick(1010, true);
  EXPECT_EQ(sm.mode(), SafetyMode::kSettling);
  sm.OnTick(1011, true);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  EXPECT_EQ(sm.reason(), "estimator died");
}

TEST(SafetyStateMachine, ADampFaultCutsASettleShortAndKeepsBothReasons) {
  SafetyStateMachine sm = RunningWithSettle(1000);
  sm.OnFault(10, "estimator died", FaultResponse::kSettle);
  sm.OnTick(11, true);
  ASSERT_EQ(sm.mode(), SafetyMode::kSettling);
  sm.OnFault(20, "controller died", FaultResponse::kSettle);  // another settle fault: still settling
  EXPECT_EQ(sm.mode(), SafetyMode::kSettling);
  sm.OnFault(30, "go2-driver died", FaultResponse::kDamp);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  EXPECT_EQ(sm.reason(), "estimator died; then go2-driver died");
  // A damp fault in the same cycle as the settle fault: no settle at all.
  SafetyStateMachine sm2 = RunningWithSettle(1000);
  sm2.OnFault(10, "estimator died", FaultResponse::kSettle);
  sm2.OnFault(10, "go2-driver died", FaultResponse::kDamp);
  sm2.OnTick(11, true);
  EXPECT_EQ(sm2.mode(), SafetyMode::kDamping);
}

TEST(SafetyStateMachine, SettlingIsOnlyFromArmedOrRunningAndOnlyWhenConfigured) {
  SafetyStateMachine standby({.settle_ns = 1000});
  standby.OnStartupComplete(0);
  standby.OnFault(1, "estimator died", FaultResponse::kSettle);
  standby.OnTick(2, true);
  EXPECT_EQ(standby.mode(), SafetyMode::kDamping) << "the legs are not under control in STANDBY";
  SafetyStateMachine off = RunningWithSettle(0);
  off.OnFault(10, "estimator died", FaultResponse::kSettle);
  off.OnTick(11, true);
  EXPECT_EQ(off.mode(), SafetyMode::kDamping) << "settle_ns = 0: every fault damps at once";
}

TEST(SafetyStateMachine, DampSettlesDampNowAndTheEStopDampAtOnce) {
  SafetyStateMachine sm = RunningWithSettle(1000);
  RequestResult r = sm.OnRequest(10, OperatorCommand::kDamp, false, "");
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(sm.mode(), SafetyMode::kSettling);
  EXPECT_NE(r.message.find("settling"), std::string::npos) << r.message;
  EXPECT_FALSE(sm.OnRequest(11, OperatorCommand::kArm, false, "").accepted);
  EXPECT_FALSE(sm.OnRequest(11, OperatorCommand::kClear, false, "").accepted);
  EXPECT_FALSE(sm.OnRequest(11, OperatorCommand::kDisarm, false, "").accepted);
  r = sm.OnRequest(12, OperatorCommand::kDampNow, false, "");
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(sm.mode(), SafetyMode::kDamping);
  EXPECT_EQ(sm.reason(), "operator e-stop (locomanip damp --now)");

  SafetyStateMachine latch = RunningWithSettle(1000);
  latch.OnRequest(10, OperatorCommand::kDamp, false, "");
  latch.OnEStop(11, "e-stop latch engaged (cli)");
  EXPECT_EQ(latch.mode(), SafetyMode::kDamping);

  SafetyStateMachine standby({.settle_ns = 1000});
  standby.OnStartupComplete(0);
  standby.OnRequest(1, OperatorCommand::kDamp, false, "");
  EXPECT_EQ(standby.mode(), SafetyMode::kDamping) << "nothing to settle from STANDBY";
}

}  // namespace
}  // namespace locomanip::daemon
