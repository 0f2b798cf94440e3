#include "wbc/whole_body/wbc_cycle.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "daemon/runtime/log.hpp"

namespace locomanip::wbc {
namespace {

// wbc::EstimatorStatus values kOk, kPredictOnly, kInitialized, kDiverged (wbc::IsUsable) are 0..3.
constexpr bool EstimateUsable(uint32_t status) noexcept {
  return status <= 3;
}

int64_t Ns(double ms) noexcept {
  return static_cast<int64_t>(ms * 1e6);
}

// The QP's full-order state from the estimate (base) and the joint encoders (legs, arm).
void FillMeasuredState(const ipc::BaseEstimate& est, const ipc::Go2State& state, const ipc::ArmState& arm,
                       WbcInput* in) noexcept {
  for (int i = 0; i < 3; ++i) in->q(i) = est.position[i];
  for (int i = 0; i < 4; ++i) in->q(3 + i) = est.quat[i];
  for (int i = 0; i < 3; ++i) in->v(i) = est.linear_velocity[i];
  for (int i = 0; i < 3; ++i) in->v(3 + i) = est.angular_velocity_body[i];
  for (int j = 0; j < 12; ++j) {
    in->q(7 + j) = state.q[j];
    in->v(6 + j) = state.dq[j];
  }
  for (int j = 0; j < 4; ++j) {
    in->q(19 + j) = arm.q[j];
    in->v(18 + j) = arm.dq[j];
  }
}

// The estimated foot sphere centres (world), FR FL RR RL.
std::array<Eigen::Vector3d, 4> FeetFromEstimate(const ipc::BaseEstimate& est) noexcept {
  std::array<Eigen::Vector3d, 4> feet;
  for (int l = 0; l < 4; ++l)
    feet[static_cast<std::size_t>(l)] =
        Eigen::Vector3d(est.foot_position[3 * l], est.foot_position[3 * l + 1], est.foot_position[3 * l + 2]);
  return feet;
}

// The QP's targets: the trunk and the forces from `target`, the swing feet from their curves.
void FillTargets(const PlanSample& target, const mpc::ContactMask& stance,
                 const std::array<SwingSample, 4>& swing, WbcInput* in) noexcept {
  for (std::size_t l = 0; l < 4; ++l) {
    in->stance[l] = stance[l];
    in->force[l] = target.force[l];
    in->swing_position[l] = swing[l].position;
    in->swing_velocity[l] = swing[l].velocity;
    in->swing_acceleration[l] = swing[l].acceleration;
  }
  in->com_position = target.p;
  in->com_velocity = target.v;
  in->com_acceleration = target.a;
  in->rotation = model::RotationZYX<double>(target.theta);
  in->angular_velocity = target.omega;
  in->angular_acceleration = target.omega_dot;
}

}  // namespace

WbcCycle::WbcCycle(const model::RobotDescription& description, const mpc::GaitSchedule& schedule,
                   const Eigen::Vector3d& p_TC_T, double foot_radius, const WbcCycleConfig& config,
                   int64_t period_ns)
    : config_(config),
      period_ns_(period_ns),
      schedule_(schedule),
      robot_(model::BuildRobotModel(description)),
      foot_radius_(foot_radius),
      qp_(description, p_TC_T, config.qp, config.model, config.arm_wrench),
      stand_(robot_, config.stand),
      swing_(schedule_, config.swing_height),
      late_lift_off_(config.late_lift_off),
      settle_(schedule_, robot_.TotalMass(), std::abs(robot_.gravity_W.z()), config.settle),
      fallback_(robot_, config.fallback),
      com_data_(robot_) {
  for (int j = 0; j < 4; ++j) arm_effort_(j) = robot_.effort[12 + j];
  machine_.Configure(WbcModeConfig{config.max_qp_failures});
  result_.arm.source = 2;
  for (auto& f : result_.arm.finger_target) f = std::numeric_limits<float>::quiet_NaN();
  if (config.dump_capacity > 0) dump_.reserve(static_cast<std::size_t>(config.dump_capacity));
}

// The newest valid plan (an invalid one is counted and ignored: the last valid one stays).
void WbcCycle::ReadPlan() noexcept {
  if (inputs_.plan_freshness == ipc::Freshness::kNoData || plan_read_->header.seq == last_plan_seq_) return;
  last_plan_seq_ = plan_read_->header.seq;
  if (plan_read_->valid) {
    std::swap(plan_, plan_read_);
    have_plan_ = true;
    ++valid_in_a_row_;
  } else {
    ++counters_.invalid_plans;
    valid_in_a_row_ = 0;
  }
}

WbcModeInputs WbcCycle::ModeInputs(int64_t now_ns, ipc::Freshness arm_freshness) noexcept {
  const double t = now_ns * 1e-9;
  plan_age_ns_ = have_plan_ ? now_ns - plan_->state_stamp_ns : std::numeric_limits<int64_t>::max();
  // A held plan is usable for --plan-hold-ms and no longer than its own horizon: beyond it the sampler can
  // only repeat the last stage (a fixed position with a moving velocity), and the settle does better.
  const int64_t plan_horizon_ns =
      have_plan_ ? static_cast<int64_t>(plan_->horizon * plan_->sampling_time * 1e9) : 0;
  WbcModeInputs mi;
  mi.state_fresh = inputs_.state_freshness == ipc::Freshness::kFresh;
  mi.armed = inputs_.armed;
  mi.arm_fresh = arm_freshness == ipc::Freshness::kFresh;
  mi.estimate_ok =
      inputs_.estimate_freshness == ipc::Freshness::kFresh && EstimateUsable(inputs_.estimate.status);
  mi.plan_fresh = have_plan_ && plan_age_ns_ <= Ns(config_.plan_timeout_ms);
  mi.plan_usable = have_plan_ && plan_age_ns_ <= Ns(config_.plan_hold_ms) && plan_age_ns_ < plan_horizon_ns;
  if (!mi.plan_fresh) valid_in_a_row_ = 0;
  mi.plan_steady = mi.plan_fresh && valid_in_a_row_ >= config_.resume_after_plans;
  mi.stance_reached = stand_.phase() == StandPhase::kStanding;
  mi.settle_complete = machine_.mode() == WbcMode::kSettling && settle_.AllStance(t);
  mi.settle_at_rest = machine_.mode() == WbcMode::kSettling && settle_.AtRest(t);
  return mi;
}

// The state the settle's wrench closes the loop on: the whole robot's CoM from the full model (in_.q, in_.v,
// filled by FillMeasuredState of this cycle).
void WbcCycle::MeasureForSettle() noexcept {
  const ipc::BaseEstimate& est = inputs_.estimate;
  model::CenterOfMassJacobian(robot_, com_data_, in_.q);  // also sets p_WCcm (via the centroidal matrix)
  settle_now_.com = com_data_.p_WCcm;
  settle_now_.com_velocity = com_data_.J_com * in_.v;
  settle_now_.rotation =
      Eigen::Quaterniond(est.quat[0], est.quat[1], est.quat[2], est.quat[3]).toRotationMatrix();
  settle_now_.omega = Eigen::Vector3d(est.angular_velocity_world[0], est.angular_velocity_world[1],
                                      est.angular_velocity_world[2]);
  settle_now_.feet = FeetFromEstimate(est);
}

// The machine's actions, in its order (wbc_mode_machine.hpp).
void WbcCycle::CarryOut(const WbcModeActions& a, int64_t now_ns) noexcept {
  if (a.reset_stand) stand_.Reset();
  if (a.start_stand_up) stand_.StartStandUp(now_ns, inputs_.state);
  if (a.reset_swing) {
    swing_.Reset();
    late_lift_off_.Reset();
  }
  if (a.start_settle) {
    FillMeasuredState(inputs_.estimate, inputs_.state, inputs_.arm, &in_);
    MeasureForSettle();
    settle_.Start(now_ns * 1e-9, target_, schedule_.ContactAt(now_ns * 1e-9), settle_now_);
  }
}

void WbcCycle::ComputeQp(int64_t now_ns) noexcept {
  // The machine hands the QP control only from tracking, which needs a plan; settling samples its footholds.
  LOCOMANIP_DEMAND(have_plan_, "the WBC's QP is in charge without a plan ever tracked");
  const double t = now_ns * 1e-9;
  const bool settling = machine_.mode() == WbcMode::kSettling;
  const ipc::ArmState& arm = inputs_.arm;
  FillMeasuredState(inputs_.estimate, inputs_.state, arm, &in_);
  mpc::ContactMask stance_mask;
  if (settling) {
    MeasureForSettle();
    settle_.Sample(t, settle_now_, &target_);
    stance_mask = settle_.StanceAt(t);
  } else {
    SamplePlan(*plan_, now_ns, &target_);
    stance_mask = schedule_.ContactAt(t);
    late_lift_off_.Apply(t, schedule_, inputs_.state.foot_force, &stance_mask);
    counters_.late_lift_offs = late_lift_off_.holds();
  }
  feet_ = FeetFromEstimate(inputs_.estimate);
  for (int l = 0; l < 4; ++l)
    footholds_[static_cast<std::size_t>(l)] =
        Eigen::Vector3d(plan_->foothold[l][0], plan_->foothold[l][1], plan_->foothold[l][2] + foot_radius_);
  swing_.Update(t, stance_mask, feet_, footholds_, &swing_sample_);
  FillTargets(target_, stance_mask, swing_sample_, &in_);
  // The arm torque actually commanded (the target's + the joint PD, within the actuator limits) is what the
  // QP's full-order dynamics must see. Settling holds the arm where the last plan had it, with at least the
  // settle's own gains (the NMPC's torques alone are open loop).
  for (int j = 0; j < 4; ++j) {
    const double kp = settling ? std::max(config_.arm_kp(j), config_.settle_arm_kp) : config_.arm_kp(j);
    const double kd = settling ? std::max(config_.arm_kd(j), config_.settle_arm_kd) : config_.arm_kd(j);
    const double tau = target_.tau_arm(j) + kp * std::remainder(target_.q_arm(j) - arm.q[j], 2.0 * M_PI) +
                       kd * (target_.qd_arm(j) - arm.dq[j]);
    arm_torque_(j) = std::clamp(tau, -arm_effort_(j), arm_effort_(j));
  }
  in_.arm_torque = arm_torque_;
  if (dump_.size() < dump_.capacity()) {
    dump_.emplace_back();
    ToRecord(in_, now_ns, &dump_.back());
  }
  const QpStatus st = qp_.Compute(target_, settling, &in_, &out_);
  ++counters_.qp_solves;
  counters_.qp_iterations_max =
      std::max<uint64_t>(counters_.qp_iterations_max, static_cast<uint64_t>(out_.iterations));
  const bool optimal = st == QpStatus::kOptimal && !(settling && config_.fail_settle_qp);
  const WbcModeActions a = machine_.ReportQp(optimal);
  if (a.qp_fallback) {  // the settle's own forces, without a solver (force_fallback.hpp)
    fallback_.Compute(in_, &out_.torque);
    out_.acceleration.segment<12>(6).setZero();  // the joint-velocity target stays at the measured one
  }
  CarryOut(a, now_ns);
}

void WbcCycle::FillCommands(int64_t now_ns, ipc::Freshness arm_freshness) noexcept {
  ipc::Go2Command& cmd = result_.legs;
  ipc::ArmCommand& arm_cmd = result_.arm;
  const ipc::Go2State& state = inputs_.state;
  if (QpInCharge(machine_.mode())) {
    cmd.mode = ipc::LegCommandMode::kActive;
    cmd.source = 2;
    for (int j = 0; j < 12; ++j) {
      cmd.q[j] = state.q[j];
      cmd.dq[j] = static_cast<float>(state.dq[j] + out_.acceleration(6 + j) * period_ns_ * 1e-9);
      cmd.kp[j] = 0.0f;
      cmd.kd[j] = static_cast<float>(config_.joint_kd);
      cmd.tau[j] = static_cast<float>(out_.torque(j));
    }
    arm_cmd.mode = ipc::ArmCommandMode::kTorque;
    for (int j = 0; j < 4; ++j) arm_cmd.tau[j] = static_cast<float>(arm_torque_(j));
  } else {
    stand_.Step(now_ns, state, arm_freshness == ipc::Freshness::kFresh ? inputs_.arm.q : nullptr, &cmd);
    arm_cmd.mode = ipc::ArmCommandMode::kHold;
  }
  // What this command answers, for the driver's end-to-end latency (ipc::Go2Command v2).
  cmd.state_stamp_ns = state.header.stamp_ns;
  cmd.estimate_sample_stamp_ns = inputs_.estimate.sample_stamp_ns;
  cmd.plan_stamp_ns = QpInCharge(machine_.mode()) && have_plan_ ? plan_->state_stamp_ns : 0;
  // The gripper: the reference's 0 (open) … 1 (closed) as the finger servos' target angle, 0 … 1.51 rad (the
  // proximal finger range, kinova.md §1.7). Without a fresh reference the fingers keep their last target
  // (NaN).
  if (inputs_.reference_freshness == ipc::Freshness::kFresh && std::isfinite(inputs_.reference.gripper))
    for (auto& f : arm_cmd.finger_target)
      f = static_cast<float>(std::clamp(inputs_.reference.gripper, 0.0, 1.0) * 1.51);
}

WbcCycleOutput& WbcCycle::Step(int64_t now_ns) noexcept {
  // Zeros from joints that have not answered yet are not a measurement: such a state counts as stale.
  const ipc::Freshness fa =
      inputs_.arm_freshness == ipc::Freshness::kFresh && !ipc::ArmStateMeasured(inputs_.arm)
          ? ipc::Freshness::kStale
          : inputs_.arm_freshness;
  result_.arm_freshness = fa;
  result_.mode_changed = false;
  result_.trace = false;
  ReadPlan();
  CarryOut(machine_.Update(ModeInputs(now_ns, fa)), now_ns);
  result_.mode = machine_.mode();
  result_.plan_age_ms = have_plan_ ? plan_age_ns_ * 1e-6 : -1.0;
  if (machine_.mode() == WbcMode::kDamping) {  // no trustworthy joint state: never a stale command
    result_.legs = ipc::Go2Command{};
    result_.legs.mode = ipc::LegCommandMode::kDamping;
    result_.arm.mode = ipc::ArmCommandMode::kHold;
    result_.status_text = "damping: go2.state stale";
    // Logged like every other mode: a damping of a few cycles mid-trot is otherwise seen only as the
    // stand-up that follows it.
    result_.mode_changed = logged_mode_ != WbcMode::kDamping;
    logged_mode_ = WbcMode::kDamping;
    return result_;
  }
  if (QpInCharge(machine_.mode())) ComputeQp(now_ns);
  FillCommands(now_ns, fa);

  // Mode changes are logged with the plan's age and the QP failures in a row; while tracking, the output
  // errors every 0.5 s (a coarse trace for the stack log; the recorder has everything).
  const WbcMode mode = machine_.mode();
  result_.mode = mode;
  result_.plan_age_ms = have_plan_ ? plan_age_ns_ * 1e-6 : -1.0;
  result_.qp_failures_in_row = machine_.qp_failures_in_row();
  if (mode != logged_mode_) {
    result_.mode_changed = true;
    logged_mode_ = mode;
  }
  result_.trace = (mode == WbcMode::kTracking || mode == WbcMode::kPlanHold) && ++trace_counter_ % 250 == 0;
  result_.status_text = mode != WbcMode::kSettling          ? ToString(mode)
                        : machine_.qp_failures_in_row() > 0 ? "settling: QP failed, force fallback"
                                                            : "settling: no usable NMPC plan";
  return result_;
}

}  // namespace locomanip::wbc
