// The shipped robot model standing at its nominal stance, for the claims of the WBC's unit tests
// (whole_body_controller_test.cpp, force_fallback_test.cpp): the 22-DoF model, its SRB parameters and a
// WholeBodyController on them, and a WbcInput of the robot at rest with consistent targets.
#pragma once

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/srb.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace locomanip::wbc {

struct StandingRig {
  model::RobotDescription description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  model::Model<double, 16> robot = model::BuildRobotModel(description);
  model::SrbParameters srb = model::ComputeSrbParameters(description);
  WholeBodyController wbc{robot, srb.p_TC_T, WbcConfig{}};

  // The nominal stance at rest, outputs on target, the NMPC's forces = the weight shared by the four feet.
  WbcInput Standing() const {
    WbcInput in;
    in.q.setZero();
    in.q.head<3>() = description.nominal.base_pos;
    in.q(3) = 1.0;
    for (int i = 0; i < 12; ++i) in.q(7 + i) = description.nominal.leg_q[static_cast<std::size_t>(i)];
    for (int j = 0; j < 4; ++j) in.q(19 + j) = description.nominal.arm_q[static_cast<std::size_t>(j)];
    in.v.setZero();
    in.com_position = in.q.head<3>() + srb.p_TC_T;
    // Arm torques that hold the arm still: its gravity torques at this pose.
    model::Data<double, 16> data;
    model::ForwardKinematics(robot, data, in.q);
    model::ComputeGravity(robot, data, in.q);
    in.arm_torque = data.gravity.tail<4>();
    SetStaticForces(&in);
    return in;
  }

  // The NMPC's forces stand in for a consistent set: the minimum-norm stance forces that balance gravity on
  // the trunk's six rows (Σ J_ℓ,baseᵀ f_ℓ = g_base), as the stand controller computes them.
  void SetStaticForces(WbcInput* in) const {
    model::Data<double, 16> data;
    model::ForwardKinematics(robot, data, in->q);
    model::ComputeGravity(robot, data, in->q);
    Eigen::Matrix<double, 6, 12> A = Eigen::Matrix<double, 6, 12>::Zero();
    Eigen::Matrix<double, 3, 22> J;
    for (int l = 0; l < 4; ++l) {
      if (!in->stance[static_cast<std::size_t>(l)]) continue;
      model::FramePointJacobian(robot, data, wbc.foot_frame(l), J);
      A.block<6, 3>(0, 3 * l) = J.block<3, 6>(0, 0).transpose();
    }
    const Eigen::Matrix<double, 12, 1> f =
        A.transpose() * (A * A.transpose()).completeOrthogonalDecomposition().solve(data.gravity.head<6>());
    for (int l = 0; l < 4; ++l) in->force[static_cast<std::size_t>(l)] = f.segment<3>(3 * l);
  }
};

}  // namespace locomanip::wbc
