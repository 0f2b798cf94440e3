// LateLiftOff (wbc/whole_body/late_lift_off.hpp): a foot whose scheduled swing begins while it still carries
// load stays a stance foot until it unloads or the hold's share of the swing is up; only the onset is
// delayed.
#include <gtest/gtest.h>

#include "trot_schedule.hpp"
#include "wbc/whole_body/late_lift_off.hpp"

namespace locomanip::wbc {
namespace {

mpc::GaitSchedule Trot() {
  return test::Trot(0.0);
}

// Feet 0 and 3 stand in [0, 0.2) and swing in [0.2, 0.4); feet 1 and 2 the other way round.
TEST(LateLiftOff, ALoadedFootStaysInStanceUntilItUnloadsAndIsNotHeldAgainInThatSwing) {
  const mpc::GaitSchedule gait = Trot();
  LateLiftOff rule(LateLiftOffConfig{30.0, 0.5});
  int16_t force[4] = {80, 0, 0, 10};  // foot 0 still loaded at its lift-off, foot 3 not
  mpc::ContactMask stance = gait.ContactAt(0.21);
  ASSERT_FALSE(stance[0]);
  rule.Apply(0.21, gait, force, &stance);
  EXPECT_TRUE(stance[0]);   // held
  EXPECT_FALSE(stance[3]);  // unloaded: swings on schedule
  EXPECT_TRUE(stance[1] && stance[2]);
  EXPECT_EQ(rule.holds(), 1u);

  force[0] = 5;  // it unloads: it swings, and is not held when it touches something later in the swing
  stance = gait.ContactAt(0.25);
  rule.Apply(0.25, gait, force, &stance);
  EXPECT_FALSE(stance[0]);
  force[0] = 90;
  stance = gait.ContactAt(0.27);
  rule.Apply(0.27, gait, force, &stance);
  EXPECT_FALSE(stance[0]);
  EXPECT_EQ(rule.holds(), 1u);

  // Its next stance resets the rule: at the next swing onset it is held again.
  stance = gait.ContactAt(0.45);
  rule.Apply(0.45, gait, force, &stance);
  EXPECT_TRUE(stance[0]);
  stance = gait.ContactAt(0.61);
  rule.Apply(0.61, gait, force, &stance);
  EXPECT_TRUE(stance[0]);
  EXPECT_EQ(rule.holds(), 2u);
}

TEST(LateLiftOff, AFootThatStaysLoadedIsReleasedAfterItsShareOfTheSwing) {
  const mpc::GaitSchedule gait = Trot();
  LateLiftOff rule(LateLiftOffConfig{30.0, 0.5});
  const int16_t force[4] = {80, 80, 80, 80};
  for (double t : {0.201, 0.25, 0.299}) {
    mpc::ContactMask stance = gait.ContactAt(t);
    rule.Apply(t, gait, force, &stance);
    EXPECT_TRUE(stance[0]) << "t = " << t;
  }
  mpc::ContactMask stance = gait.ContactAt(0.301);  // half of the 0.2 s swing is up
  rule.Apply(0.301, gait, force, &stance);
  EXPECT_FALSE(stance[0]);
  EXPECT_FALSE(stance[3]);
  EXPECT_EQ(rule.holds(), 2u);  // feet 0 and 3, once each
}

TEST(LateLiftOff, OffByDefaultTheScheduleIsLeftAsItIs) {
  const mpc::GaitSchedule gait = Trot();
  LateLiftOff rule;
  const int16_t force[4] = {200, 200, 200, 200};
  mpc::ContactMask stance = gait.ContactAt(0.21);
  const mpc::ContactMask scheduled = stance;
  rule.Apply(0.21, gait, force, &stance);
  EXPECT_EQ(stance, scheduled);
  EXPECT_FALSE(rule.enabled());
  EXPECT_EQ(rule.holds(), 0u);
}

}  // namespace
}  // namespace locomanip::wbc
