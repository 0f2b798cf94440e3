// From a measurement and a reference to the per-cycle parameters of KinoProblem: x̂ (centroidal momentum of
// the measured trunk twist and arm rates through A_G, trunk pose, arm joints), the contact plan of the
// horizon (mpc::PlanContacts: the gait schedule and Raibert footholds shared with the decomposition NMPC) and
// the references, which are the decomposition NMPC's (mpc/front_end.cpp) mapped onto this state:
//   SRB CoM reference p_C^ref (measured x, y integrated with the commanded heading-frame velocity, commanded
//   height) → trunk origin p^ref = p_C^ref − R(θ^ref) p_TC;  v_G^ref = commanded velocity;  θ^ref = (roll,
//   pitch, yaw integrated with the yaw rate);  k̄^ref = R I_Ḡ(q^ref) Rᵀ (0, 0, ψ̇^ref);  q^ref, q̇^ref = the arm
//   command.
//
// RT class: Prepare is noexcept and allocation-free; the constructor allocates.
#pragma once

#include <vector>

#include "locomanip/mpc/front_end.hpp"
#include "locomanip/mpc/kinocentroidal/problem.hpp"

namespace locomanip::mpc::kinocentroidal {

struct KinoMeasurement {
  double time = 0.0;          // s, the clock the gait runs on
  Vec3 p = Vec3::Zero();      // trunk origin (world)
  Vec3 theta = Vec3::Zero();  // trunk ZYX Euler angles, continuous yaw
  Vec3 p_dot = Vec3::Zero();  // trunk origin velocity (world)
  Vec3 omega = Vec3::Zero();  // trunk angular velocity (world axes)
  Vec4 q = Vec4::Zero();      // arm joints (next to their reference, see nmpc_main.cpp)
  Vec4 qd = Vec4::Zero();
  FootPositions feet{};  // contact points of the feet (world)
};

class KinoFrontEnd {
 public:
  // neutral_feet_C: the feet at the nominal stance relative to the SRB CoM, trunk axes (mpc::NmpcRobot).
  KinoFrontEnd(const KinoModel& model, const KinoConfig& config,
               const std::array<Vec3, kNumFeet>& neutral_feet_C);

  // The state x̂ of a measurement.
  State MeasuredState(const KinoMeasurement& m) const noexcept;
  // Returns false (problem untouched) if the measurement is not finite.
  // `command` gets the velocity integral's correction first (mpc::WithVelocityIntegral), as in the
  // decomposition NMPC.
  bool Prepare(const KinoMeasurement& m, const NmpcReference& command, KinoProblem& problem) noexcept;

  const GaitSchedule& gait() const noexcept { return gait_; }
  const FootPositions& planned_footholds() const noexcept { return planned_; }
  const std::array<double, kNumFeet>& planned_touchdown_time() const noexcept { return touchdown_; }

 private:
  const KinoModel& model_;
  GaitSchedule gait_;
  FootholdPlanner planner_;
  double Ts_;
  double com_shift_gain_;
  VelocityIntegral velocity_integral_;
  FootPositions planned_{};
  std::array<double, kNumFeet> touchdown_{};
  std::vector<StageParameters> stages_;
};

}  // namespace locomanip::mpc::kinocentroidal
