// Claims about the locomotion-only WBC (WholeBodyQp<12>, the quadruped with the arm as a known wrench at its
// mount; wbc/whole_body/whole_body_controller.hpp, wbc_model.hpp, arm_gravity_wrench.hpp) on the shipped
// robot: the two models split the robot exactly; the arm's gravity wrench is the NMPC's standing λ_int;
// standing with the arm still in a non-nominal pose, the locomotion WBC with that wrench carries the whole
// weight and commands the full WBC's leg torques; the wrench enters with the right sign (a downward force at
// the mount adds itself to the normal forces, a pitching moment moves load between front and rear legs);
// without it the model carries the quadruped only; the options parse strictly; the model selection feeds the
// wrench its source names; Compute does not allocate.
#include <gtest/gtest.h>

#include <string>

#include "alloc_guard.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/srb.hpp"
#include "wbc/whole_body/arm_gravity_wrench.hpp"
#include "wbc/whole_body/wbc_model.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace locomanip::wbc {
namespace {

using Wrench = Eigen::Matrix<double, 6, 1>;
constexpr double kG = 9.81;

// Normal forces: Σ f_z, and Σ over the front (FR, FL) and the rear (RR, RL) feet.
double SumFz(const WbcOutput& out) {
  return out.force[0].z() + out.force[1].z() + out.force[2].z() + out.force[3].z();
}
double FrontFz(const WbcOutput& out) {
  return out.force[0].z() + out.force[1].z();
}
double RearFz(const WbcOutput& out) {
  return out.force[2].z() + out.force[3].z();
}

struct Rig {
  model::RobotDescription description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  model::Model<double, 16> robot = model::BuildRobotModel(description);
  model::Model<double, 12> quadruped = model::BuildQuadrupedModel(description);
  model::SrbParameters srb = model::ComputeSrbParameters(description);
  ArmGravityWrench arm_gravity{description};

  LocomotionWholeBodyController Locomotion(const WbcConfig& config = WbcConfig{}) const {
    return LocomotionWholeBodyController(quadruped, srb.p_TC_T, config, srb.p_TBo_T);
  }

  // The nominal stance at rest (trunk yawed and slightly rolled, so that world and trunk axes differ), the
  // arm reaching forward and sideways (its weight then pitches and rolls the trunk), outputs on target, arm
  // torques that hold the arm still (its gravity torques), and the full model's static forces.
  WbcInput Standing() const {
    WbcInput in;
    in.q.setZero();
    in.q.head<3>() = description.nominal.base_pos;
    const Eigen::Quaterniond quat(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()));
    in.q(3) = quat.w();
    in.q(4) = quat.x();
    in.q(5) = quat.y();
    in.q(6) = quat.z();
    for (int i = 0; i < 12; ++i) in.q(7 + i) = description.nominal.leg_q[static_cast<std::size_t>(i)];
    const Eigen::Vector4d reach(0.6, -1.2, -1.6, 0.2);  // rad from the carry pose: forward and left
    for (int j = 0; j < 4; ++j)
      in.q(19 + j) = description.nominal.arm_q[static_cast<std::size_t>(j)] + reach(j);
    in.v.setZero();
    in.com_position = in.q.head<3>() + quat.toRotationMatrix() * srb.p_TC_T;
    in.rotation = quat.toRotationMatrix();
    model::Data<double, 16> data;
    model::ForwardKinematics(robot, data, in.q);
    model::ComputeGravity(robot, data, in.q);
    in.arm_torque = data.gravity.tail<4>();
    in.force = StaticForces(robot, in.q, in.stance);
    return in;
  }

  // The minimum-norm stance forces that balance gravity on a model's six trunk rows (Σ J_ℓ,baseᵀ f_ℓ =
  // g_base), as the stand controller computes them: the full robot's, or the quadruped's alone.
  template <int NJ>
  std::array<Eigen::Vector3d, 4> StaticForces(const model::Model<double, NJ>& m,
                                              const Eigen::Matrix<double, 23, 1>& q23,
                                              const std::array<bool, 4>& stance) const {
    const Eigen::Matrix<double, 7 + NJ, 1> q = q23.head<7 + NJ>();
    model::Data<double, NJ> data;
    model::ForwardKinematics(m, data, q);
    model::ComputeGravity(m, data, q);
    Eigen::Matrix<double, 6, 12> A = Eigen::Matrix<double, 6, 12>::Zero();
    Eigen::Matrix<double, 3, 6 + NJ> J;
    constexpr const char* kFeet[4] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
    for (int l = 0; l < 4; ++l) {
      if (!stance[static_cast<std::size_t>(l)]) continue;
      model::FramePointJacobian(m, data, m.FrameId(kFeet[l]), J);
      A.block<6, 3>(0, 3 * l) = J.template block<3, 6>(0, 0).transpose();
    }
    const Eigen::Matrix<double, 12, 1> f =
        A.transpose() *
        (A * A.transpose()).completeOrthogonalDecomposition().solve(data.gravity.template head<6>());
    std::array<Eigen::Vector3d, 4> forces;
    for (int l = 0; l < 4; ++l) forces[static_cast<std::size_t>(l)] = f.segment<3>(3 * l);
    return forces;
  }
};

TEST(LocomotionWbc, TheQuadrupedAndTheArmSplitTheRobot) {
  Rig rig;
  EXPECT_NEAR(rig.quadruped.TotalMass() + rig.arm_gravity.mass(), rig.robot.TotalMass(), 1e-9);
  EXPECT_NEAR(rig.arm_gravity.mass(), rig.srb.arm_mass, 1e-9);
  EXPECT_NEAR(rig.quadruped.TotalMass(), rig.srb.mass, 1e-9);
}

TEST(LocomotionWbc, ArmGravityWrenchIsTheNmpcsStandingInteractionWrench) {
  // mpc/README.md "Sign conventions": standing, f_int = M_arm g_W = (0, 0, −43.2 N), the arm pulling the
  // trunk down; and its moment at Bo is that weight at the arm's centre of mass: the full model's CoM minus
  // the quadruped's.
  Rig rig;
  const WbcInput in = rig.Standing();
  const Wrench lambda = rig.arm_gravity.Compute(in.q);
  EXPECT_NEAR(lambda(0), 0.0, 1e-12);
  EXPECT_NEAR(lambda(1), 0.0, 1e-12);
  EXPECT_NEAR(lambda(2), -rig.srb.arm_mass * kG, 1e-9);
  EXPECT_NEAR(lambda(2), -43.2, 0.1);
  model::Data<double, 16> full;
  model::ForwardKinematics(rig.robot, full, in.q);
  model::CenterOfMass(rig.robot, full, in.q);
  model::Data<double, 12> quad;
  const Eigen::Matrix<double, 19, 1> q19 = in.q.head<19>();
  model::ForwardKinematics(rig.quadruped, quad, q19);
  model::CenterOfMass(rig.quadruped, quad, q19);
  const double m_arm = rig.arm_gravity.mass();
  const Eigen::Vector3d c_arm =
      (rig.robot.TotalMass() * full.p_WCcm - rig.quadruped.TotalMass() * quad.p_WCcm) / m_arm;
  const Eigen::Matrix3d R = in.rotation;
  const Eigen::Vector3d p_Bo = in.q.head<3>() + R * rig.srb.p_TBo_T;
  EXPECT_LT((lambda.tail<3>() - (c_arm - p_Bo).cross(lambda.head<3>())).norm(), 1e-9);
  EXPECT_GT(lambda.tail<3>().norm(), 5.0);  // the reaching arm does pitch and roll the trunk (8 N·m)
}

TEST(LocomotionWbc, WithTheArmGravityWrenchItCarriesTheWholeWeightWithTheFullWbcsLegTorques) {
  Rig rig;
  const WbcInput in_full = rig.Standing();
  WholeBodyController full(rig.robot, rig.srb.p_TC_T, WbcConfig{});
  LocomotionWholeBodyController locomotion = rig.Locomotion();
  WbcInput in = in_full;
  in.arm_wrench = rig.arm_gravity.Compute(in.q);
  WbcOutput a, b;
  ASSERT_EQ(full.Compute(in_full, &a), QpStatus::kOptimal);
  ASSERT_EQ(locomotion.Compute(in, &b), QpStatus::kOptimal);
  const double weight = rig.robot.TotalMass() * kG;
  EXPECT_NEAR(SumFz(b), weight, 1e-3 * weight);
  EXPECT_LT(b.acceleration.head<6>().norm(), 1e-3);
  EXPECT_EQ(b.acceleration.tail<4>().norm(), 0.0);  // not in the model
  // Static, the leg rows of both models are the same (the legs' own gravity, J_legᵀ f), so the torques
  // differ only as far as the forces do; those are not identical because the QP is a soft trade-off
  // (ε ‖v̇‖², γ1 ‖τ‖² against γ2 ‖f − f_des‖² and γ3 ‖δ‖²) solved over two different mass matrices, and the
  // full model's arm rows add their own residual (its τ_a only holds the arm to round-off). Measured
  // 1.5e-8 N·m and 5e-8 N; asserted 1e-6 N·m and 1e-5 N (round-off of a different factorisation stays far
  // below, a sign or lever-arm error in the wrench would be ≥ 0.1 N·m).
  for (int j = 0; j < 12; ++j) EXPECT_NEAR(b.torque(j), a.torque(j), 1e-6) << "joint " << j;
  for (int l = 0; l < 4; ++l)
    EXPECT_LT((b.force[static_cast<std::size_t>(l)] - a.force[static_cast<std::size_t>(l)]).norm(), 1e-5)
        << l;
}

TEST(LocomotionWbc, ADownwardForceAtTheMountAddsItselfToTheNormalForces) {
  // γ2 small: the dynamics, not the reference forces, decide the forces (at 1e7 the QP would rather keep
  // f_des and let the trunk accelerate).
  Rig rig;
  WbcConfig config;
  config.gamma_force = 1e-3;
  LocomotionWholeBodyController locomotion = rig.Locomotion(config);
  WbcInput in = rig.Standing();
  in.arm_wrench = rig.arm_gravity.Compute(in.q);
  WbcOutput still, loaded;
  ASSERT_EQ(locomotion.Compute(in, &still), QpStatus::kOptimal);
  in.arm_wrench(2) -= 50.0;  // 50 N more, downward (world −z), at Bo
  ASSERT_EQ(locomotion.Compute(in, &loaded), QpStatus::kOptimal);
  EXPECT_NEAR(SumFz(still), rig.robot.TotalMass() * kG, 0.05);
  EXPECT_NEAR(SumFz(loaded) - SumFz(still), 50.0, 0.05);
  EXPECT_LT(loaded.acceleration.head<6>().norm(), 1e-3);
}

TEST(LocomotionWbc, APitchingMomentAtTheMountMovesLoadToTheFrontLegs) {
  // +τ_y (world y = the trunk's left, yawed by 0.4 rad) turns the nose down: the front legs must push harder
  // and the rear legs less, the total unchanged. The trunk's pitch axis is its own y: apply the moment about
  // it.
  Rig rig;
  WbcConfig config;
  config.gamma_force = 1e-3;
  LocomotionWholeBodyController locomotion = rig.Locomotion(config);
  WbcInput in = rig.Standing();
  in.arm_wrench = rig.arm_gravity.Compute(in.q);
  WbcOutput still, pitched;
  ASSERT_EQ(locomotion.Compute(in, &still), QpStatus::kOptimal);
  in.arm_wrench.tail<3>() += 10.0 * in.rotation.col(1);  // 10 N·m nose down
  ASSERT_EQ(locomotion.Compute(in, &pitched), QpStatus::kOptimal);
  EXPECT_GT(FrontFz(pitched) - FrontFz(still), 5.0);
  EXPECT_LT(RearFz(pitched) - RearFz(still), -5.0);
  EXPECT_NEAR(SumFz(pitched), SumFz(still), 0.05);
  EXPECT_LT(pitched.acceleration.head<6>().norm(), 1e-3);
}

TEST(LocomotionWbc, WithoutTheArmWrenchTheModelCarriesTheQuadrupedOnly) {
  Rig rig;
  LocomotionWholeBodyController locomotion = rig.Locomotion();
  WbcInput in = rig.Standing();
  in.arm_wrench.setZero();
  // Reference forces for the quadruped alone: the QP meets them and holds the trunk still.
  in.force = rig.StaticForces(rig.quadruped, in.q, in.stance);
  WbcOutput own, plans;
  ASSERT_EQ(locomotion.Compute(in, &own), QpStatus::kOptimal);
  const double quad_weight = rig.quadruped.TotalMass() * kG;
  EXPECT_NEAR(SumFz(own), quad_weight, 1e-3 * quad_weight);
  EXPECT_LT(own.acceleration.head<6>().norm(), 1e-3);
  // The plan's forces carry the arm too (43 N more, and its 8 N·m): γ2 = 1e7 keeps them (to 0.3 %), and the
  // model, which lacks the arm, explains the surplus as the trunk accelerating up, M_arm g / m_quad ≈ 2.9
  // m/s² (the ablation "locomotion (no arm wrench)" in closed loop: the CoM output's defect, not the forces,
  // absorbs the error).
  in.force = rig.Standing().force;
  ASSERT_EQ(locomotion.Compute(in, &plans), QpStatus::kOptimal);
  const double weight = rig.robot.TotalMass() * kG;
  EXPECT_NEAR(SumFz(plans), weight, 3e-3 * weight);
  EXPECT_GT(plans.defect_norm, 1.0);  // the outputs cannot be met: the model's trunk is not in equilibrium
  EXPECT_NEAR(plans.acceleration(2), rig.arm_gravity.mass() * kG / rig.quadruped.TotalMass(), 0.3);
}

TEST(WbcModel, ParsesTheModelAndTheWrenchSourceAndNamesTheAllowedValues) {
  EXPECT_EQ(ParseWbcModel("full"), WbcModel::kFull);
  EXPECT_EQ(ParseWbcModel("locomotion"), WbcModel::kLocomotion);
  EXPECT_EQ(ParseArmWrenchSource("plan"), ArmWrenchSource::kPlan);
  EXPECT_EQ(ParseArmWrenchSource("gravity"), ArmWrenchSource::kGravity);
  EXPECT_EQ(ParseArmWrenchSource("none"), ArmWrenchSource::kNone);
  try {
    ParseWbcModel("locomotion_only");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--wbc-model: 'locomotion_only' is not one of full, locomotion");
  }
  try {
    ParseArmWrenchSource("Plan");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--arm-wrench: 'Plan' is not one of plan, gravity, none");
  }
  EXPECT_STREQ(ToString(ParseWbcModel(ToString(WbcModel::kLocomotion))), "locomotion");
  EXPECT_STREQ(ToString(ParseArmWrenchSource(ToString(ArmWrenchSource::kGravity))), "gravity");
}

TEST(WbcModel, FeedsTheWrenchItsSourceNames) {
  Rig rig;
  const WbcInput standing = rig.Standing();
  PlanSample target;
  target.lambda_int << 1.0, -2.0, -40.0, 0.5, -0.3, 0.1;
  const Wrench gravity = rig.arm_gravity.Compute(standing.q);
  WbcOutput out;
  const auto wrench = [&](WbcModel m, ArmWrenchSource s, bool settling) {
    WbcModelQp qp(rig.description, rig.srb.p_TC_T, WbcConfig{}, m, s);
    WbcInput in = standing;
    in.arm_wrench.setConstant(7.0);
    EXPECT_EQ(qp.Compute(target, settling, &in, &out), QpStatus::kOptimal);
    return Wrench(in.arm_wrench);
  };
  EXPECT_EQ(wrench(WbcModel::kLocomotion, ArmWrenchSource::kPlan, false), target.lambda_int);
  EXPECT_LT((wrench(WbcModel::kLocomotion, ArmWrenchSource::kPlan, true) - gravity).norm(),
            1e-12);  // settling
  EXPECT_LT((wrench(WbcModel::kLocomotion, ArmWrenchSource::kGravity, false) - gravity).norm(), 1e-12);
  EXPECT_EQ(wrench(WbcModel::kLocomotion, ArmWrenchSource::kNone, false), Wrench::Zero());
  EXPECT_EQ(wrench(WbcModel::kFull, ArmWrenchSource::kPlan, false), Wrench::Constant(7.0));  // not used

  // The full selection is today's controller, to the bit.
  WbcModelQp selected(rig.description, rig.srb.p_TC_T, WbcConfig{}, WbcModel::kFull,
                      ArmWrenchSource::kGravity);
  WholeBodyController direct(rig.robot, rig.srb.p_TC_T, WbcConfig{});
  WbcInput in = standing;
  WbcOutput a, b;
  ASSERT_EQ(selected.Compute(target, false, &in, &a), QpStatus::kOptimal);
  ASSERT_EQ(direct.Compute(standing, &b), QpStatus::kOptimal);
  for (int j = 0; j < 12; ++j) EXPECT_EQ(a.torque(j), b.torque(j));
}

TEST(LocomotionWbc, ComputeDoesNotAllocate) {
  Rig rig;
  WbcModelQp qp(rig.description, rig.srb.p_TC_T, WbcConfig{}, WbcModel::kLocomotion,
                ArmWrenchSource::kGravity);
  WbcInput in = rig.Standing();
  PlanSample target;
  WbcOutput out;
  ASSERT_EQ(qp.Compute(target, false, &in, &out), QpStatus::kOptimal);  // warm up
  test::AllocationGuard guard;
  for (int i = 0; i < 10; ++i) {
    in.stance = (i % 2) ? std::array<bool, 4>{true, false, false, true}
                        : std::array<bool, 4>{false, true, true, false};
    (void)qp.Compute(target, i % 3 == 0, &in, &out);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::wbc
