// Claims about the settle's force fallback (wbc/whole_body/force_fallback.hpp) on the shipped robot model: at
// the stand, given the QP's own forces, it commands the QP's own torques (two formulations of the same leg
// dynamics agree); it clips forces to the friction pyramid and never pulls; a swing foot is driven towards
// its target through its own leg's joints only; Compute does not allocate.
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "standing_rig.hpp"
#include "wbc/whole_body/force_fallback.hpp"

namespace locomanip::wbc {
namespace {

TEST(ForceFallback, AtTheStandWithTheQpsForcesItCommandsTheQpsTorques) {
  StandingRig rig;
  WbcInput in = rig.Standing();
  WbcOutput out;
  ASSERT_EQ(rig.wbc.Compute(in, &out), QpStatus::kOptimal);
  for (int l = 0; l < 4; ++l) in.force[static_cast<std::size_t>(l)] = out.force[static_cast<std::size_t>(l)];
  ForceFallback fallback(rig.robot, ForceFallbackConfig{});
  Eigen::Matrix<double, 12, 1> tau;
  fallback.Compute(in, &tau);
  // The QP's v̇ at rest is ~1e-3 (its test above): M_legs v̇ is far below 0.05 N·m.
  EXPECT_LT((tau - out.torque).cwiseAbs().maxCoeff(), 0.05) << tau.transpose() << "\n"
                                                            << out.torque.transpose();
  EXPECT_GT(tau.cwiseAbs().maxCoeff(), 1.0) << "standing takes torque at the knees";
}

TEST(ForceFallback, ForcesOutsideThePyramidAreClippedAndAFootNeverPulls) {
  StandingRig rig;
  WbcInput in = rig.Standing();
  ForceFallbackConfig config;
  config.friction = 0.5;
  ForceFallback fallback(rig.robot, config);
  in.force[0] = Eigen::Vector3d(100.0, -80.0, 40.0);  // |f_x|, |f_y| ≫ μ f_z
  in.force[1] = Eigen::Vector3d(10.0, 10.0, -30.0);   // a pull
  Eigen::Matrix<double, 12, 1> tau;
  fallback.Compute(in, &tau);
  EXPECT_TRUE(fallback.applied_force(0).isApprox(Eigen::Vector3d(20.0, -20.0, 40.0)))
      << fallback.applied_force(0).transpose();
  EXPECT_TRUE(fallback.applied_force(1).isZero()) << fallback.applied_force(1).transpose();
  EXPECT_TRUE(fallback.applied_force(2).isApprox(in.force[2])) << "a force inside the pyramid is kept";
}

TEST(ForceFallback, ASwingFootIsDrivenTowardsItsTargetByItsOwnLegOnly) {
  StandingRig rig;
  WbcInput in = rig.Standing();
  in.stance[1] = false;  // FL in swing, its target at the foot: only the bias forces
  model::Data<double, 16> data;
  model::ForwardKinematics(rig.robot, data, in.q);
  const Eigen::Vector3d foot = model::FramePosition(rig.robot, data, rig.wbc.foot_frame(1));
  in.swing_position[1] = foot;
  ForceFallbackConfig config;
  ForceFallback fallback(rig.robot, config);
  Eigen::Matrix<double, 12, 1> at_target, below_target;
  fallback.Compute(in, &at_target);
  in.swing_position[1] = foot + Eigen::Vector3d(0.0, 0.0, 0.05);  // the target 5 cm higher
  fallback.Compute(in, &below_target);
  const Eigen::Matrix<double, 12, 1> d = below_target - at_target;
  EXPECT_TRUE(d.head<3>().isZero() && d.tail<6>().isZero()) << "only FL's joints change: " << d.transpose();
  // The change is the leg's Jacobian transpose times the PD's force: 0.05 m × kp straight up.
  Eigen::Matrix<double, 3, 22> J;
  model::FramePointJacobian(rig.robot, data, rig.wbc.foot_frame(1), J);
  const Eigen::Vector3d force = J.block<3, 3>(0, 9).transpose().partialPivLu().solve(d.segment<3>(3));
  EXPECT_TRUE(force.isApprox(Eigen::Vector3d(0.0, 0.0, 0.05 * config.swing_kp), 1e-9)) << force.transpose();
}

TEST(ForceFallback, RefusesNegativeGainsAndAFrictionOutsideItsRange) {
  StandingRig rig;
  ForceFallbackConfig bad;
  bad.swing_kd = -1.0;
  EXPECT_THROW(ForceFallback(rig.robot, bad), std::invalid_argument);
  bad = ForceFallbackConfig{};
  bad.friction = 0.0;
  EXPECT_THROW(ForceFallback(rig.robot, bad), std::invalid_argument);
}

TEST(ForceFallback, ComputeDoesNotAllocate) {
  StandingRig rig;
  WbcInput in = rig.Standing();
  in.stance[2] = false;
  ForceFallback fallback(rig.robot, ForceFallbackConfig{});
  Eigen::Matrix<double, 12, 1> tau;
  fallback.Compute(in, &tau);  // warm
  test::AllocationGuard guard;
  for (int i = 0; i < 10; ++i) fallback.Compute(in, &tau);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::wbc
