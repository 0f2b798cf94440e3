// From a measurement and a reference to the per-cycle parameters of NmpcProblem: x̂, D̄ = D(q̂_arm), the contact
// mask and foot positions of every stage (measured stance feet; Raibert footholds for feet that touch down inside
// the horizon) and the reference trajectory. This is what the NMPC process runs before each solve; tests and the
// benchmark use it too.
//
// RT class: Prepare is noexcept and allocation-free; the constructor allocates.
#pragma once

#include "locomanip/model/floating_arm.hpp"
#include "locomanip/mpc/gait.hpp"
#include "locomanip/mpc/problem.hpp"
#include "locomanip/mpc/velocity_integral.hpp"

#include <vector>

namespace locomanip::mpc {

// Commands, filled by the caller (teleop / task layer).
struct NmpcReference {
  Vec3 velocity = Vec3::Zero();  // desired CoM velocity in the heading frame (x forward, y left; z ignored), m/s
  double yaw_rate = 0.0;         // rad/s
  double height = 0.30;          // CoM height above the ground, m
  double roll = 0.0;             // rad
  double pitch = 0.0;            // rad
  Eigen::Vector4d arm_q = Eigen::Vector4d(0.0, 3.8, 5.6, 0.0);  // arm joint positions q_s^ref (rad)
  Eigen::Vector4d arm_qd = Eigen::Vector4d::Zero();             // q̇_s^ref (rad/s)
};

struct NmpcMeasurement {
  double time = 0.0;     // s, the clock the gait runs on
  StateVector x = StateVector::Zero();  // x̂ in the NMPC's coordinates (SRB CoM, Euler angles with continuous yaw)
  FootPositions feet{};  // current contact points of the feet (world); those in stance become r_ℓ
};

// The contact plan of a horizon of N stages of Ts from `time`, shared by both NMPC formulations (this one and
// mpc/kinocentroidal): per stage the stance mask and contact points (the measured foot `feet_now` for a stance
// that has begun, the Raibert foothold for one that starts inside the horizon), and the next touchdown point and
// time of every foot. p, v: SRB centre of mass and its velocity (world), yaw: trunk yaw now. neutral_shift (world,
// only x, y used): moves the footholds' neutral point from p, e.g. to the whole-robot centre of mass (the
// decomposition NMPC: p + WholeBodyComShift, issue #7); zero keeps it at p. RT: noexcept, no allocation.
void PlanContacts(const GaitSchedule& gait, const FootholdPlanner& planner, double time, const FootPositions& feet_now,
                  const Vec3& p, const Vec3& v, double yaw, const NmpcReference& ref, double Ts, int N,
                  StageParameters* stages, FootPositions& footholds, std::array<double, kNumFeet>& touchdown,
                  const Vec3& neutral_shift = Vec3::Zero()) noexcept;

// The command with the velocity integral's correction added (velocity_integral.hpp): advances `integral` with the
// heading-frame error between command.velocity and the measured CoM velocity v_world at trunk yaw `yaw`. Shared by
// both NMPC formulations. RT: noexcept, no allocation.
NmpcReference WithVelocityIntegral(VelocityIntegral& integral, double time, const Vec3& v_world, double yaw,
                                   const NmpcReference& command) noexcept;

class NmpcFrontEnd {
 public:
  NmpcFrontEnd(const NmpcRobot& robot, const NmpcConfig& config);

  // Returns false (problem untouched) if D(q̂_arm) is not positive definite or x̂ is not finite.
  bool Prepare(const NmpcMeasurement& m, const NmpcReference& ref, NmpcProblem& problem) noexcept;

  const GaitSchedule& gait() const noexcept { return gait_; }
  const FootholdPlanner& footholds() const noexcept { return planner_; }
  // The next touchdown point of each foot planned in the last Prepare (world) and its time.
  const FootPositions& planned_footholds() const noexcept { return planned_; }
  const std::array<double, kNumFeet>& planned_touchdown_time() const noexcept { return touchdown_; }
  // The footholds' neutral-point shift of the last Prepare (world, z = 0): foothold.com_shift_gain × the planar
  // offset of the whole-robot CoM (SRB + arm) from the SRB CoM.
  const Vec3& foothold_shift() const noexcept { return foothold_shift_; }
  // Commanded CoM velocity in world axes at yaw ψ.
  static Vec3 WorldVelocity(const NmpcReference& ref, double yaw) noexcept;

 private:
  model::Model<double, 4> arm_;
  model::ArmData<double> arm_data_;
  GaitSchedule gait_;
  FootholdPlanner planner_;
  SrbConstants constants_;
  double Ts_ = 1.0 / 60.0;
  double arm_mass_fraction_ = 0.0;  // M_arm / (m_SRB + M_arm)
  double com_shift_gain_ = 1.0;     // NmpcConfig::foothold_com_shift_gain
  Vec3 foothold_shift_ = Vec3::Zero();
  VelocityIntegral velocity_integral_;
  FootPositions planned_{};
  std::array<double, kNumFeet> touchdown_{};
  std::vector<StageParameters> stages_;  // horizon-sized buffer of PlanContacts
};

}  // namespace locomanip::mpc
