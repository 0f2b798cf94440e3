// The arm's gravity wrench on the trunk at the arm mount Bo: the known external wrench the locomotion-only
// WBC (whole_body_controller.hpp, WholeBodyQp<12>) applies when the plan has no interaction wrench (the
// kino-centroidal baseline plans λ_int = 0), or while settling (no plan to sample; the arm is held still).
//
// The arm subsystem is everything from the arm base body down (mount plate included: model::BuildArmModel,
// the same bodies model::BuildQuadrupedModel leaves out, so quadruped + arm = the full robot). Standing still
// each of its links pulls the trunk with its weight m_i g at its centre of mass c_i, i.e. the wrench at Bo
//     f_int = M_arm g_W,   τ_int = (c − p_Bo) × M_arm g_W      (c: the arm's centre of mass, world)
// in the NMPC's λ_int convention (the wrench the arm exerts on the trunk, at Bo, world axes; mpc/README.md
// "Sign conventions"): standing, f_int = (0, 0, −43.2 N). The arm's own dynamics (its accelerations, the
// reaction of its motor torques beyond gravity) are not in it: this is the static part only.
//
// RT class: the constructor allocates (setup); Compute is noexcept and allocation-free.
#pragma once

#include <Eigen/Core>

#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"

namespace locomanip::wbc {

class ArmGravityWrench {
 public:
  // Throws model::DescriptionError on a description without the arm (as BuildArmModel).
  explicit ArmGravityWrench(const model::RobotDescription& description);

  // q: the full-order configuration (WbcInput::q: trunk pose, 12 leg joints, 4 arm joints). Returns
  // λ = (f_int, τ_int).
  Eigen::Matrix<double, 6, 1> Compute(const Eigen::Matrix<double, 23, 1>& q) noexcept;

  double mass() const noexcept { return arm_.TotalMass(); }

 private:
  model::Model<double, 4> arm_;
  model::Data<double, 4> data_;
  Eigen::Matrix3d R_TB_;  // the arm base frame in the trunk frame (model::SrbParameters::R_TB)
  Eigen::Matrix<double, 11, 1> q_arm_ = Eigen::Matrix<double, 11, 1>::Zero();
};

}  // namespace locomanip::wbc
