#include "wbc/whole_body/arm_gravity_wrench.hpp"

#include <Eigen/Geometry>

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/srb.hpp"

namespace locomanip::wbc {

ArmGravityWrench::ArmGravityWrench(const model::RobotDescription& description)
    : arm_(model::BuildArmModel(description)),
      data_(arm_),
      R_TB_(model::ComputeSrbParameters(description).R_TB) {}

Eigen::Matrix<double, 6, 1> ArmGravityWrench::Compute(const Eigen::Matrix<double, 23, 1>& q) noexcept {
  // The arm model's floating base at Bo: placed at the world origin with the arm base's world orientation, so
  // that its centre of mass comes out relative to Bo (the moment arm c − p_Bo) without the trunk's position.
  const Eigen::Quaterniond quat_WT(q(3), q(4), q(5), q(6));
  const Eigen::Quaterniond quat_WB(quat_WT.normalized().toRotationMatrix() * R_TB_);
  q_arm_.head<3>().setZero();
  q_arm_(3) = quat_WB.w();
  q_arm_(4) = quat_WB.x();
  q_arm_(5) = quat_WB.y();
  q_arm_(6) = quat_WB.z();
  q_arm_.tail<4>() = q.tail<4>();
  model::ForwardKinematics(arm_, data_, q_arm_);
  model::CenterOfMass(arm_, data_, q_arm_);
  const Eigen::Vector3d weight = data_.total_mass * arm_.gravity_W;
  Eigen::Matrix<double, 6, 1> lambda;
  lambda.head<3>() = weight;
  lambda.tail<3>() = data_.p_WCcm.cross(weight);
  return lambda;
}

}  // namespace locomanip::wbc
