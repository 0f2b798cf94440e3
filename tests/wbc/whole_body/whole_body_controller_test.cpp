// Claims about the eq. (12) QP (wbc/whole_body/whole_body_controller.hpp) on the shipped robot model:
// standing at the nominal stance with zero output errors it holds the robot (Newton: the normal forces carry the
// whole weight, arm included, the trunk does not accelerate); it keeps the forces in the friction pyramid when
// the desired forces leave it; a swing foot's acceleration follows its output dynamics; the arm's torques load
// the trunk; Compute does not allocate.
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/srb.hpp"
#include "standing_rig.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace locomanip::wbc {
namespace {

using Rig = StandingRig;

TEST(WholeBodyController, HoldsTheStandingRobotWithTheWholeWeightOnTheFeet) {
  Rig rig;
  const WbcInput in = rig.Standing();
  WbcOutput out;
  ASSERT_EQ(rig.wbc.Compute(in, &out), QpStatus::kOptimal);
  double fz = 0;
  for (const auto& f : out.force) fz += f.z();
  EXPECT_NEAR(fz, rig.robot.TotalMass() * 9.81, 1e-3 * rig.robot.TotalMass() * 9.81);
  EXPECT_LT(out.acceleration.head<6>().norm(), 1e-3) << out.acceleration.transpose();
  EXPECT_LT(out.acceleration.tail<4>().norm(), 1e-3);  // the arm's gravity torques hold the arm
  for (int j = 0; j < 12; ++j) EXPECT_LT(std::abs(out.torque(j)), rig.robot.effort[static_cast<std::size_t>(j)]);
}

TEST(WholeBodyController, ForcesStayInsideTheFrictionPyramid) {
  Rig rig;
  WbcInput in = rig.Standing();
  for (auto& f : in.force) f.x() = 2.0 * f.z();  // far outside μ = 0.6
  WbcOutput out;
  ASSERT_EQ(rig.wbc.Compute(in, &out), QpStatus::kOptimal);
  const double mu = rig.wbc.config().friction;
  for (const auto& f : out.force) {
    EXPECT_LE(std::abs(f.x()), mu * f.z() + 1e-6);
    EXPECT_LE(std::abs(f.y()), mu * f.z() + 1e-6);
    EXPECT_GE(f.z(), -1e-9);
  }
}

TEST(WholeBodyController, SwingFootAccelerationFollowsItsOutputDynamics) {
  Rig rig;
  WbcInput in = rig.Standing();
  in.stance = {false, true, true, false};  // FR and RL swing (trot pair A)
  rig.SetStaticForces(&in);  // on two feet the trunk cannot be balanced exactly: it will accelerate a little
  model::Data<double, 16> data;
  model::ForwardKinematics(rig.robot, data, in.q);
  const int fr = rig.wbc.foot_frame(0);
  const Eigen::Vector3d p = model::FramePosition(rig.robot, data, fr);
  in.swing_position[0] = p + Eigen::Vector3d(0, 0, 0.01);  // 1 cm above: K_P · 0.01 = 4 m/s² up
  in.swing_position[3] = model::FramePosition(rig.robot, data, rig.wbc.foot_frame(3));
  WbcOutput out;
  ASSERT_EQ(rig.wbc.Compute(in, &out), QpStatus::kOptimal);
  EXPECT_DOUBLE_EQ(out.force[0].norm(), 0.0);
  Eigen::Matrix<double, 3, 22> J;
  model::FramePointJacobian(rig.robot, data, fr, J);
  const Eigen::Vector3d a = J * out.acceleration;  // v = 0: no bias

  // The swing leg's own torques can produce any foot acceleration relative to the trunk, so the defect is tiny
  // and ÿ ≈ −K_P y (to 1 %).
  EXPECT_NEAR(a.z(), rig.wbc.config().swing.kp * 0.01, 0.04);
  EXPECT_NEAR(a.x(), 0.0, 0.04);
  EXPECT_NEAR(a.y(), 0.0, 0.04);
}

TEST(WholeBodyController, ArmTorquesLoadTheTrunk) {
  // More shoulder torque than gravity needs accelerates the arm, and its reaction must reach the trunk: with the
  // forces held near the NMPC's (γ2 = 1e7) it shows as a trunk acceleration the outputs then correct.
  Rig rig;
  WbcInput in = rig.Standing();
  WbcOutput still, pushed;
  ASSERT_EQ(rig.wbc.Compute(in, &still), QpStatus::kOptimal);
  in.arm_torque(1) += 5.0;
  ASSERT_EQ(rig.wbc.Compute(in, &pushed), QpStatus::kOptimal);
  EXPECT_GT(std::abs(pushed.acceleration(19)), 0.1);
  EXPECT_GT((pushed.acceleration.head<6>() - still.acceleration.head<6>()).norm(), 0.05);
}

TEST(WholeBodyController, ComputeDoesNotAllocate) {
  Rig rig;
  WbcInput in = rig.Standing();
  WbcOutput out;
  ASSERT_EQ(rig.wbc.Compute(in, &out), QpStatus::kOptimal);  // warm up
  in.stance = {false, true, true, false};
  test::AllocationGuard guard;
  for (int i = 0; i < 10; ++i) {
    in.stance = (i % 2) ? std::array<bool, 4>{true, false, false, true} : std::array<bool, 4>{false, true, true, false};
    (void)rig.wbc.Compute(in, &out);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::wbc
