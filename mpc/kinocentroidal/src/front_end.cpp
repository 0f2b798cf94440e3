#include "locomanip/mpc/kinocentroidal/front_end.hpp"

#include "locomanip/model/floating_arm.hpp"

namespace locomanip::mpc::kinocentroidal {

KinoFrontEnd::KinoFrontEnd(const KinoModel& model, const KinoConfig& config,
                           const std::array<Vec3, kNumFeet>& neutral_feet_C)
    : model_(model),
      gait_(config.gait),
      planner_(neutral_feet_C, config.foothold),
      Ts_(config.sampling_time),
      com_shift_gain_(config.foothold_com_shift_gain),
      velocity_integral_(config.velocity_integral),
      stages_(static_cast<std::size_t>(config.horizon)) {}

State KinoFrontEnd::MeasuredState(const KinoMeasurement& m) const noexcept {
  State x;
  Vec3 v_G, k_bar;
  model_.MomentumFromVelocity(m.theta, m.q, m.p_dot, m.omega, m.qd, &v_G, &k_bar);
  x << v_G, k_bar, m.p, m.theta, m.q;
  return x;
}

bool KinoFrontEnd::Prepare(const KinoMeasurement& m, const NmpcReference& command,
                           KinoProblem& problem) noexcept {
  const State x0 = MeasuredState(m);
  if (!x0.allFinite()) return false;
  problem.SetInitialState(x0);
  const int N = problem.dims().N;
  // Contacts from the SRB CoM (the point the decomposition NMPC and the footholds' neutral offsets refer to).
  const Vec3& p_TC = model_.srb().p_TC_T;
  const Mat3 R = model::RotationZYX<double>(m.theta);
  const Vec3 p_C = m.p + R * p_TC, v_C = m.p_dot + m.omega.cross(R * p_TC);
  const double yaw0 = m.theta.z();
  const NmpcReference ref = WithVelocityIntegral(velocity_integral_, m.time, v_C, yaw0, command);
  // Footholds about the whole-robot CoM, as the decomposition NMPC's (mpc/front_end.cpp says why: with the
  // arm reaching out, footholds about the SRB CoM let the trot creep forward; measured here before this
  // shift, pick-and-place with a zero command: 0.06–0.085 m/s, the hand 0.23 m past the box at the grasp).
  const Vec3 p_G = m.p + R * model_.Kinematics(m.q).c;
  const Vec3 shift = com_shift_gain_ * Vec3(p_G.x() - p_C.x(), p_G.y() - p_C.y(), 0.0);
  PlanContacts(gait_, planner_, m.time, m.feet, p_C, v_C, yaw0, ref, Ts_, N, stages_.data(), planned_,
               touchdown_, shift);
  for (int k = 0; k < N; ++k) problem.SetStage(k, stages_[k]);

  const Mat3 I_bar = model_.Kinematics(ref.arm_q).I_bar;
  Vec3 p_ref(p_C.x(), p_C.y(), ref.height);
  Input u_ref = Input::Zero();
  u_ref.segment<4>(ui::kQd) = ref.arm_qd;
  for (int k = 0; k <= N; ++k) {
    const double yaw_k = yaw0 + k * Ts_ * ref.yaw_rate;
    const Vec3 v_k = NmpcFrontEnd::WorldVelocity(ref, yaw_k);
    const Vec3 th(ref.roll, ref.pitch, yaw_k);
    const Mat3 Rk = model::RotationZYX<double>(th);
    State xr;
    xr << v_k, Rk * I_bar * Rk.transpose() * Vec3(0.0, 0.0, ref.yaw_rate), p_ref - Rk * p_TC, th, ref.arm_q;
    problem.SetReference(k, xr, u_ref);
    p_ref += Ts_ * v_k;
  }
  return true;
}

}  // namespace locomanip::mpc::kinocentroidal
