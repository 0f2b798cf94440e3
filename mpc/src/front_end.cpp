#include "locomanip/mpc/front_end.hpp"

#include <cmath>

namespace locomanip::mpc {

namespace {
std::array<Vec3, kNumFeet> NeutralFeet(const NmpcRobot& robot) {
  std::array<Vec3, kNumFeet> n{};
  for (int l = 0; l < kNumFeet; ++l) n[l] = robot.nominal_foot_C[l];
  return n;
}
}  // namespace

NmpcFrontEnd::NmpcFrontEnd(const NmpcRobot& robot, const NmpcConfig& config)
    : arm_(robot.arm),
      arm_data_(arm_),
      gait_(config.gait),
      planner_(NeutralFeet(robot), config.foothold),
      constants_(
          MakeSrbConstants(robot, config.sampling_time, config.baumgarte_alpha, config.baumgarte_beta)),
      Ts_(config.sampling_time),
      arm_mass_fraction_(robot.arm_mass / (robot.srb_parameters.mass + robot.arm_mass)),
      com_shift_gain_(config.foothold_com_shift_gain),
      velocity_integral_(config.velocity_integral),
      stages_(static_cast<std::size_t>(config.horizon)) {}

Vec3 NmpcFrontEnd::WorldVelocity(const NmpcReference& ref, double yaw) noexcept {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vec3(c * ref.velocity.x() - s * ref.velocity.y(), s * ref.velocity.x() + c * ref.velocity.y(), 0.0);
}

void PlanContacts(const GaitSchedule& gait, const FootholdPlanner& planner, double time,
                  const FootPositions& feet_now, const Vec3& p, const Vec3& v, double yaw,
                  const NmpcReference& ref, double Ts, int N, StageParameters* stages,
                  FootPositions& footholds, std::array<double, kNumFeet>& touchdown,
                  const Vec3& neutral_shift) noexcept {
  const Vec3 v_ref0 = NmpcFrontEnd::WorldVelocity(ref, yaw);
  // The planner measures its neutral point from the point it is given: moving that point moves every
  // foothold.
  const Vec3 p_neutral = p + Vec3(neutral_shift.x(), neutral_shift.y(), 0.0);
  const ContactMask now = gait.ContactAt(time);
  // Next touchdown of every foot (for the plan and the swing trajectories of the WBC).
  for (int l = 0; l < kNumFeet; ++l) {
    const double t_switch = gait.NextSwitch(l, time);
    const double t_td = now[l] ? gait.NextSwitch(l, t_switch + 1e-6) : t_switch;
    touchdown[l] = t_td;
    footholds[l] = std::isfinite(t_td) ? planner.Foothold(l, p_neutral, v, yaw, v_ref0, ref.yaw_rate,
                                                          t_td - time, gait.stance_duration())
                                       : feet_now[l];
  }
  for (int k = 0; k < N; ++k) {
    const double tk = time + k * Ts;
    StageParameters& sp = stages[k];
    sp.contact = gait.ContactAt(tk);
    for (int l = 0; l < kNumFeet; ++l) {
      sp.feet[l] = feet_now[l];
      if (!sp.contact[l]) continue;
      // Same stance as now → the measured foot; a stance that starts later → its Raibert foothold.
      const double s_now = gait.StanceStart(l, time), s_k = gait.StanceStart(l, tk);
      const bool same_stance = now[l] && (s_now == s_k || std::abs(s_k - s_now) < 1e-6);  // (−∞ == −∞: stand)
      if (!same_stance) {
        const double t_td = gait.StanceStart(l, tk);
        sp.feet[l] =
            planner.Foothold(l, p_neutral, v, yaw, v_ref0, ref.yaw_rate, t_td - time, gait.stance_duration());
      }
    }
  }
}

NmpcReference WithVelocityIntegral(VelocityIntegral& integral, double time, const Vec3& v_world, double yaw,
                                   const NmpcReference& command) noexcept {
  NmpcReference ref = command;
  if (!integral.enabled()) return ref;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d v_heading(c * v_world.x() + s * v_world.y(), -s * v_world.x() + c * v_world.y());
  const Eigen::Vector2d& b = integral.Update(time, command.velocity.head<2>(), v_heading);
  ref.velocity.head<2>() += b;
  return ref;
}

bool NmpcFrontEnd::Prepare(const NmpcMeasurement& m, const NmpcReference& command,
                           NmpcProblem& problem) noexcept {
  if (!m.x.allFinite()) return false;
  const NmpcReference ref =
      WithVelocityIntegral(velocity_integral_, m.time, m.x.segment<3>(xi::kV), m.x(xi::kTheta + 2), command);
  // D̄ = D(q̂_arm), frozen over the horizon (Section IV-A).
  const ArmVector q_arm = m.x.segment<10>(xi::kArm);
  model::ComputeArmMassGravityJacobian(arm_, arm_data_, q_arm);
  const Vec3 p = m.x.segment<3>(xi::kP), v = m.x.segment<3>(xi::kV);
  // Footholds about the whole-robot CoM, not the SRB's (issue #7). In a trot the two stance feet of a
  // diagonal pair are a line contact: contact forces have no moment about that line, so a weight whose line
  // of action misses it (the arm reaching forward moves the composite CoM ahead of the SRB CoM) can only be
  // balanced by accelerating the CoM: the robot falls forward into a walk until the Raibert velocity terms
  // place the feet ahead of it, a steady creep. Raibert (1986, Legged Robots That Balance) and the MIT
  // Cheetah 3 (Di Carlo et al., IROS 2018) centre the foothold's neutral point on the body's CoM; with the
  // arm's mass M that CoM is c = (m p + M c_arm) / (m + M), so the planar shift is M / (m + M) (c_arm − p).
  // Measured (trot in place, zero command, arm joint 2 at 1.25 … 2.0 rad): shift 5.6–6.8 cm, creep 0.11–0.15
  // m/s without it, < 0.01 with it.
  model::CenterOfMass(arm_, arm_data_.rigid_body, model::ArmFreeConfiguration<double>(q_arm));
  const Vec3& arm_com = arm_data_.rigid_body.p_WCcm;
  foothold_shift_ =
      com_shift_gain_ * arm_mass_fraction_ * Vec3(arm_com.x() - p.x(), arm_com.y() - p.y(), 0.0);
  if (!problem.SetFrozenMassMatrix(arm_data_.D)) return false;
  problem.SetInitialState(m.x);

  const int N = problem.dims().N;
  const double yaw0 = m.x(xi::kTheta + 2);
  PlanContacts(gait_, planner_, m.time, m.feet, p, v, yaw0, ref, Ts_, N, stages_.data(), planned_, touchdown_,
               foothold_shift_);
  for (int k = 0; k < N; ++k) problem.SetStage(k, stages_[k]);
  // Reference: heading-frame velocity integrated from the measured position, height, roll/pitch, yaw rate;
  // arm joints. The arm-base entries follow from the constraint (their weights are 0 in the paper).
  Vec3 p_ref(p.x(), p.y(), ref.height);
  for (int k = 0; k <= N; ++k) {
    const double yaw_k = yaw0 + k * Ts_ * ref.yaw_rate;
    const Vec3 v_k = WorldVelocity(ref, yaw_k);
    const StateVector xr = MakeConsistentState(constants_, p_ref, v_k, Vec3(ref.roll, ref.pitch, yaw_k),
                                               Vec3(0.0, 0.0, ref.yaw_rate), ref.arm_q, ref.arm_qd);
    problem.SetReference(k, xr);
    p_ref += Ts_ * v_k;
  }
  return true;
}

}  // namespace locomanip::mpc
