// locomanip-wbc: the 500 Hz whole-body controller process of the decomposition stack (lockstep rank 3).
//
// Reads go2.state, arm.state, estimate (locomanip-estimator, rank 1), nmpc.plan (locomanip-nmpc, rank 2),
// reference (gripper) and supervisor.status; writes go2.command (leg torques of the eq. (12) QP) and
// arm.command (the NMPC's arm torques, applied directly). The modes (waiting, standing-up, tracking,
// plan-hold, settling, safe-stance, damping) are decided by wbc::WbcModeMachine (wbc_mode_machine.hpp, which
// says when and why); this file reads the inputs, carries out the machine's actions and computes each mode's
// commands: the QP from the plan (tracking, plan-hold) or from the settle target (settling), the stand
// controller otherwise. The QP runs on the robot model --wbc-model names (full, or the quadruped alone with
// the arm's wrench from --arm-wrench: wbc_model.hpp); the arm's commands are the same for both.
//
// RT class: the loop is allocation-free, lock-free and exception-free; set-up throws with a clear message.
#include <CLI/CLI.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "config/world/world_spec.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "drivers/common/output_gate.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/floating_arm.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/kinocentroidal/config.hpp"
#include "locomanip/mpc/robot.hpp"
#include "wbc/stand/stand_controller.hpp"
#include "wbc/whole_body/input_log.hpp"
#include "wbc/whole_body/plan_sampler.hpp"
#include "wbc/whole_body/settle_target.hpp"
#include "wbc/whole_body/swing_planner.hpp"
#include "wbc/whole_body/wbc_mode_machine.hpp"
#include "wbc/whole_body/wbc_model.hpp"

namespace {

using namespace locomanip;

// wbc::EstimatorStatus values kOk, kPredictOnly, kInitialized, kDiverged (wbc::IsUsable) are 0..3.
constexpr bool EstimateUsable(uint32_t status) noexcept { return status <= 3; }

int64_t Ns(double ms) { return static_cast<int64_t>(ms * 1e6); }

// The QP's full-order state from the estimate (base) and the joint encoders (legs, arm).
void FillMeasuredState(const ipc::BaseEstimate& est, const ipc::Go2State& state, const ipc::ArmState& arm,
                       wbc::WbcInput* in) noexcept {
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
void FillTargets(const wbc::PlanSample& target, const mpc::ContactMask& stance,
                 const std::array<wbc::SwingSample, 4>& swing, wbc::WbcInput* in) noexcept {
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

int main(int argc, char** argv) {
  CLI::App app{"locomanip whole-body controller: NMPC plan + estimate → leg torques (QP, eq. (12)), arm torques"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "wbc", 500);
  std::string robot_path = model::DefaultRobotDescriptionPath();
  std::string nmpc_config_path = mpc::DefaultNmpcConfigPath();
  std::string gait = "trot";
  double gait_start_s = std::numeric_limits<double>::quiet_NaN();
  double state_timeout_ms = 20, estimate_timeout_ms = 20, plan_timeout_ms = 60, plan_hold_ms = 300;
  double swing_height = 0.08, arm_kp = 0.0, arm_kd = 0.0, joint_kd = 0.0;
  int max_qp_failures = 5;
  wbc::WbcConfig config;
  wbc::StandConfig stand_config;
  app.add_option("--robot", robot_path, "robot description YAML");
  app.add_option("--nmpc-config", nmpc_config_path, "NMPC configuration (gait timing, friction, force bounds)");
  app.add_option("--gait", gait, "contact schedule: stand | trot (must match the NMPC's)")
      ->check(CLI::IsMember({"stand", "trot"}));
  app.add_option("--gait-start-s", gait_start_s, "clock time (s) the trot starts at (default: the config's)");
  app.add_option("--state-timeout-ms", state_timeout_ms, "go2.state / arm.state older than this: damping");
  app.add_option("--estimate-timeout-ms", estimate_timeout_ms, "estimate older than this: safe stance");
  app.add_option("--plan-timeout-ms", plan_timeout_ms, "newest valid plan older than this: plan-hold");
  app.add_option(
      "--plan-hold-ms", plan_hold_ms,
      "track a stale plan at most this long after its stamp, and never beyond its horizon; then settle");
  app.add_option("--max-qp-failures", max_qp_failures, "consecutive failed QPs before the safe stance")
      ->check(CLI::Range(1, 1000));
  wbc::SettleConfig settle_config;
  double settle_arm_kp = 30.0, settle_arm_kd = 3.0;
  app.add_option(
         "--settle-time-constant-s", settle_config.time_constant_s,
         "settling without a plan: the trunk's braking time constant (wbc/whole_body/settle_target.hpp)")
      ->check(CLI::Range(0.01, 5.0))
      ->capture_default_str();
  app.add_option("--settle-arm-kp", settle_arm_kp,
                 "settling: least arm joint stiffness around the last plan's arm (N·m/rad)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  app.add_option("--settle-arm-kd", settle_arm_kd, "settling: least arm joint damping (N·m·s/rad)")
      ->check(CLI::Range(0.0, 1e2))
      ->capture_default_str();
  int resume_after_plans = 6;
  app.add_option("--resume-after-plans", resume_after_plans,
                 "valid plans in a row before the QP takes over again after a settle or the safe stance")
      ->check(CLI::Range(1, 600))
      ->capture_default_str();
  app.add_option("--swing-height", swing_height, "swing apex above the higher end point (m)")
      ->check(CLI::Range(0.0, 0.2));
  app.add_option("--kp", config.com.kp, "K_P of every output (paper: 400)")->check(CLI::Range(0.0, 1e4));
  app.add_option("--kd", config.com.kd, "K_D of every output (paper: 40)")->check(CLI::Range(0.0, 1e3));
  app.add_option("--gamma-force", config.gamma_force, "γ2, GRF tracking weight (paper: 1e7)");
  app.add_option("--gamma-defect", config.gamma_defect, "γ3, output defect weight (paper: 1e6)");
  app.add_option("--joint-kd", joint_kd, "joint damping added by the driver around the QP's joint velocities");
  app.add_option("--arm-kp", arm_kp, "arm joint stiffness around the plan's arm state (0: torques only, paper)");
  app.add_option("--arm-kd", arm_kd, "arm joint damping around the plan's arm velocities");
  std::string arm_pd_config;
  app.add_option("--arm-pd-config", arm_pd_config,
                 "per-joint arm PD gains from the arm_pd section of this file (config/kinocentroidal.yaml: the "
                 "baseline's arm tracking); overrides --arm-kp/--arm-kd; \"\" = none");
  double supervisor_timeout_ms = 200;
  app.add_option("--supervisor-timeout-ms", supervisor_timeout_ms,
                 "supervisor.status older than this (wall ms): not armed, as the drivers' gate decides");
  std::string dump_path;
  int dump_capacity = 15000;
  app.add_option("--dump-inputs", dump_path,
                 "write every tracking cycle's QP inputs to this file at exit (locomanip bench wbc; \"\" = off)");
  app.add_option("--dump-capacity", dump_capacity, "cycles kept for --dump-inputs (preallocated)")
      ->check(CLI::Range(1, 1'000'000));
  std::string world_path;
  app.add_option("--world", world_path,
                 "world file (config/worlds/*.yaml): the arm's rotor inertia of the robot as built");
  std::string wbc_model_name = "full", arm_wrench_name = "plan";
  app.add_option(
         "--wbc-model", wbc_model_name,
         "the QP's robot model: full (22 DoF, arm included) | locomotion (18 DoF quadruped, the arm as a "
         "wrench at its mount; wbc/README.md)")
      ->capture_default_str();
  app.add_option(
         "--arm-wrench", arm_wrench_name,
         "--wbc-model locomotion: the arm's wrench on the trunk: plan (the plan's λ_int: decomposition) | "
         "gravity (the arm's weight at its measured joints: the kino-centroidal baseline) | none (ablation)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  wbc::WbcModel wbc_model;
  wbc::ArmWrenchSource arm_wrench;
  try {  // before the process context: a usage error, not a start-up failure
    wbc_model = wbc::ParseWbcModel(wbc_model_name);
    arm_wrench = wbc::ParseArmWrenchSource(arm_wrench_name);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "locomanip-wbc: %s\n", e.what());
    return 2;
  }
  config.orientation = config.com;
  config.swing = config.com;

  try {
    runtime::ProcessContext ctx(options);
    // The robot as built: the world's identified arm rotor inertia, if it gives one (as locomanip-nmpc).
    auto description = model::LoadRobotDescription(robot_path);
    if (!world_path.empty()) {
      const config::WorldSpec world = config::LoadWorld(world_path);
      if (const auto& j = world.actuators.arm.controller_armature()) model::SetArmArmature(description, *j);
    }
    const mpc::NmpcRobot nmpc_robot = mpc::MakeNmpcRobot(description);
    const mpc::NmpcConfig nmpc_config = mpc::LoadNmpcConfig(nmpc_config_path);
    mpc::GaitParameters gait_parameters = nmpc_config.gait;
    gait_parameters.type = gait == "trot" ? mpc::GaitType::kTrot : mpc::GaitType::kStand;
    if (std::isfinite(gait_start_s)) gait_parameters.start_time = gait_start_s;
    const mpc::GaitSchedule schedule(gait_parameters);
    config.friction = nmpc_config.friction_coefficient;
    config.fz_max = nmpc_config.max_normal_force;
    const model::Model<double, 16> robot = model::BuildRobotModel(description);
    // Arm joint PD around the plan's arm state (the kino-centroidal baseline plans no arm torques: Section IV-D).
    Eigen::Vector4d arm_kp_j = Eigen::Vector4d::Constant(arm_kp), arm_kd_j = Eigen::Vector4d::Constant(arm_kd);
    if (!arm_pd_config.empty()) {
      const mpc::kinocentroidal::ArmPdGains pd = mpc::kinocentroidal::LoadKinoConfig(arm_pd_config).arm_pd;
      arm_kp_j = pd.kp;
      arm_kd_j = pd.kd;
    }
    Eigen::Vector4d arm_effort, arm_torque = Eigen::Vector4d::Zero();
    for (int j = 0; j < 4; ++j) arm_effort(j) = robot.effort[12 + j];
    wbc::WbcModelQp controller(description, nmpc_robot.srb_parameters.p_TC_T, config, wbc_model, arm_wrench);
    std::fprintf(stderr, "locomanip-wbc: %s\n", controller.Describe().c_str());
    if (wbc_model == wbc::WbcModel::kLocomotion && arm_wrench == wbc::ArmWrenchSource::kPlan &&
        !arm_pd_config.empty())
      std::fprintf(
          stderr,
          "locomanip-wbc: warning: --arm-wrench plan with --arm-pd-config (the kino-centroidal baseline's "
          "arm PD): that NMPC plans λ_int = 0, so this runs without an arm wrench; --arm-wrench gravity is "
          "the baseline's\n");
    wbc::StandController stand(robot, stand_config);
    wbc::SwingPlanner swing(schedule, swing_height);
    const double robot_mass = robot.TotalMass();

    ipc::LatestReader<ipc::Go2State> state_in(ctx.stack(), "go2.state");
    ipc::LatestReader<ipc::ArmState> arm_in(ctx.stack(), "arm.state");
    ipc::LatestReader<ipc::BaseEstimate> estimate_in(ctx.stack(), "estimate");
    ipc::LatestReader<ipc::NmpcPlan> plan_in(ctx.stack(), "nmpc.plan");
    ipc::LatestWriter<ipc::Go2Command> legs_out(ctx.stack(), "go2.command");
    ipc::LatestWriter<ipc::ArmCommand> arm_out(ctx.stack(), "arm.command");
    ipc::LatestReader<ipc::Reference> reference_in(ctx.stack(), "reference");  // the gripper command only
    drivers::SupervisorGate armed(ctx.stack(), static_cast<int64_t>(supervisor_timeout_ms * 1e6));

    auto& health = ctx.health();
    health.DeclareInput(0, "go2.state");
    health.DeclareInput(1, "arm.state");
    health.DeclareInput(2, "estimate");
    health.DeclareInput(3, "nmpc.plan");
    health.DeclareInput(4, "supervisor.status");
    health.DeclareCounter(0, "qp_solves");
    health.DeclareCounter(1, "qp_failures");
    health.DeclareCounter(2, "plan_hold_cycles");
    health.DeclareCounter(3, "safe_stance_entries");
    health.DeclareCounter(4, "invalid_plans_seen");
    health.DeclareCounter(5, "qp_iterations_max");
    health.DeclareCounter(6, "settle_entries");
    health.DeclareCounter(7, "qp_model_dof");  // 22: --wbc-model full, 18: locomotion (wbc_model.hpp)
    const uint64_t qp_model_dof = wbc_model == wbc::WbcModel::kFull ? 22 : 18;

    // Preallocated loop state (the NmpcPlan is 8.9 kB: two copies, the newest read and the newest valid).
    ipc::Go2State state{};
    ipc::ArmState arm{};
    ipc::BaseEstimate est{};
    auto plan_read = std::make_unique<ipc::NmpcPlan>();
    auto plan = std::make_unique<ipc::NmpcPlan>();
    bool have_plan = false;
    uint64_t last_plan_seq = 0;
    ipc::Go2Command cmd{};
    ipc::Reference reference{};
    ipc::ArmCommand arm_cmd{};
    arm_cmd.source = 2;
    for (auto& f : arm_cmd.finger_target) f = std::numeric_limits<float>::quiet_NaN();
    wbc::WbcInput in;
    wbc::WbcOutput out;
    wbc::PlanSample target;  // this cycle's QP target; at a settle's start, the last tracked one
    std::array<wbc::SwingSample, 4> swing_sample{};
    std::array<Eigen::Vector3d, 4> feet = wbc::ZeroFeet(), footholds = wbc::ZeroFeet();
    wbc::WbcModeMachine machine;
    machine.Configure(wbc::WbcModeConfig{max_qp_failures});
    wbc::SettleTarget settle(schedule, robot_mass, std::abs(robot.gravity_W.z()), settle_config);
    wbc::WbcMode logged_mode = wbc::WbcMode::kWaiting;
    uint64_t trace_counter = 0;
    uint64_t qp_solves = 0, invalid_plans = 0, qp_iterations_max = 0;
    int valid_in_a_row = 0;  // consecutive valid plans while fresh (WbcModeInputs::plan_steady)
    const double foot_radius = nmpc_robot.foot_radius;
    std::vector<wbc::WbcInputRecord> dump;
    if (!dump_path.empty()) dump.reserve(static_cast<std::size_t>(dump_capacity));  // no allocation in the loop

    // The state the settle's wrench closes the loop on: the whole robot's CoM from the full model (in.q,
    // in.v).
    model::Data<double, 16> com_data(robot);
    wbc::SettleMeasurement settle_now;
    const auto measure_for_settle = [&]() {                // after FillMeasuredState of this cycle
      model::CenterOfMassJacobian(robot, com_data, in.q);  // also sets p_WCcm (via the centroidal matrix)
      settle_now.com = com_data.p_WCcm;
      settle_now.com_velocity = com_data.J_com * in.v;
      settle_now.rotation =
          Eigen::Quaterniond(est.quat[0], est.quat[1], est.quat[2], est.quat[3]).toRotationMatrix();
      settle_now.omega = Eigen::Vector3d(est.angular_velocity_world[0], est.angular_velocity_world[1],
                                         est.angular_velocity_world[2]);
      settle_now.feet = FeetFromEstimate(est);
    };
    // The machine's actions, in its order (wbc_mode_machine.hpp).
    const auto carry_out = [&](const wbc::WbcModeActions& a, int64_t now_ns) {
      if (a.reset_stand) stand.Reset();
      if (a.start_stand_up) stand.StartStandUp(now_ns, state);
      if (a.reset_swing) swing.Reset();
      if (a.start_settle) {
        FillMeasuredState(est, state, arm, &in);
        measure_for_settle();
        settle.Start(now_ns * 1e-9, target, schedule.ContactAt(now_ns * 1e-9), settle_now);
      }
    };

    ctx.Ready();
    machine.Activate();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &health);
    loop.Run([&](const runtime::CycleInfo& c) {
      const ipc::Freshness fs = state_in.Check(c.now_ns, Ns(state_timeout_ms), &state);
      const ipc::Freshness fa_read = arm_in.Check(c.now_ns, Ns(state_timeout_ms), &arm);
      // Zeros from joints that have not answered yet are not a measurement: such a state counts as stale.
      const ipc::Freshness fa =
          fa_read == ipc::Freshness::kFresh && !ipc::ArmStateMeasured(arm) ? ipc::Freshness::kStale : fa_read;
      const ipc::Freshness fe = estimate_in.Check(c.now_ns, Ns(estimate_timeout_ms), &est);
      const ipc::Freshness fp = plan_in.Check(c.now_ns, Ns(plan_timeout_ms), plan_read.get());
      int64_t sup_age = -1;
      ipc::Freshness fsup;
      const bool is_armed = armed.Check(runtime::MonotonicNowNs(), &sup_age, &fsup) == drivers::GateReason::kPass;
      const auto age = [&](ipc::Freshness f, int64_t stamp) { return f == ipc::Freshness::kNoData ? -1 : c.now_ns - stamp; };
      health.SetInput(0, fs, age(fs, state.header.stamp_ns));
      health.SetInput(1, fa, age(fa, arm.header.stamp_ns));
      health.SetInput(2, fe, age(fe, est.header.stamp_ns));
      health.SetInput(3, fp, age(fp, plan_read->header.stamp_ns));
      health.SetInput(4, fsup, sup_age);

      // The newest valid plan (an invalid one is counted and ignored: the last valid one stays).
      if (fp != ipc::Freshness::kNoData && plan_read->header.seq != last_plan_seq) {
        last_plan_seq = plan_read->header.seq;
        if (plan_read->valid) {
          std::swap(plan, plan_read);
          have_plan = true;
          ++valid_in_a_row;
        } else {
          ++invalid_plans;
          valid_in_a_row = 0;
        }
      }
      const double t = c.now_ns * 1e-9;
      const int64_t plan_age = have_plan ? c.now_ns - plan->state_stamp_ns : std::numeric_limits<int64_t>::max();
      // A held plan is usable for --plan-hold-ms and no longer than its own horizon: beyond it the sampler
      // can only repeat the last stage (a fixed position with a moving velocity), and the settle does better.
      const int64_t plan_horizon_ns =
          have_plan ? static_cast<int64_t>(plan->horizon * plan->sampling_time * 1e9) : 0;
      wbc::WbcModeInputs mi;
      mi.state_fresh = fs == ipc::Freshness::kFresh;
      mi.armed = is_armed;
      mi.arm_fresh = fa == ipc::Freshness::kFresh;
      mi.estimate_ok = fe == ipc::Freshness::kFresh && EstimateUsable(est.status);
      mi.plan_fresh = have_plan && plan_age <= Ns(plan_timeout_ms);
      mi.plan_usable = have_plan && plan_age <= Ns(plan_hold_ms) && plan_age < plan_horizon_ns;
      if (!mi.plan_fresh) valid_in_a_row = 0;
      mi.plan_steady = mi.plan_fresh && valid_in_a_row >= resume_after_plans;
      mi.stance_reached = stand.phase() == wbc::StandPhase::kStanding;
      mi.settle_complete = machine.mode() == wbc::WbcMode::kSettling && settle.AllStance(t);
      carry_out(machine.Update(mi), c.now_ns);
      if (machine.mode() == wbc::WbcMode::kDamping) {  // no trustworthy joint state: never a stale command
        cmd = ipc::Go2Command{};
        cmd.mode = ipc::LegCommandMode::kDamping;
        arm_cmd.mode = ipc::ArmCommandMode::kHold;
        legs_out.Publish(cmd, c.now_ns);
        arm_out.Publish(arm_cmd, c.now_ns);
        health.SetStatusText("damping: go2.state stale");
        return runtime::CycleAction::kContinue;
      }

      if (wbc::QpInCharge(machine.mode())) {
        const bool settling = machine.mode() == wbc::WbcMode::kSettling;
        FillMeasuredState(est, state, arm, &in);
        mpc::ContactMask stance_mask;
        if (settling) {
          measure_for_settle();
          settle.Sample(t, settle_now, &target);
          stance_mask = settle.StanceAt(t);
        } else {
          wbc::SamplePlan(*plan, c.now_ns, &target);
          stance_mask = schedule.ContactAt(t);
        }
        feet = FeetFromEstimate(est);
        for (int l = 0; l < 4; ++l)
          footholds[static_cast<std::size_t>(l)] =
              Eigen::Vector3d(plan->foothold[l][0], plan->foothold[l][1], plan->foothold[l][2] + foot_radius);
        swing.Update(t, stance_mask, feet, footholds, &swing_sample);
        FillTargets(target, stance_mask, swing_sample, &in);
        // The arm torque actually commanded (the target's + the joint PD, within the actuator limits) is what
        // the QP's full-order dynamics must see. Settling holds the arm where the last plan had it, with at
        // least the settle's own gains (the NMPC's torques alone are open loop).
        for (int j = 0; j < 4; ++j) {
          const double kp = settling ? std::max(arm_kp_j(j), settle_arm_kp) : arm_kp_j(j);
          const double kd = settling ? std::max(arm_kd_j(j), settle_arm_kd) : arm_kd_j(j);
          const double tau = target.tau_arm(j) + kp * std::remainder(target.q_arm(j) - arm.q[j], 2.0 * M_PI) +
                             kd * (target.qd_arm(j) - arm.dq[j]);
          arm_torque(j) = std::clamp(tau, -arm_effort(j), arm_effort(j));
        }
        in.arm_torque = arm_torque;
        if (!dump_path.empty() && dump.size() < dump.capacity()) {
          dump.emplace_back();
          wbc::ToRecord(in, c.now_ns, &dump.back());
        }
        const wbc::QpStatus st = controller.Compute(target, settling, &in, &out);
        ++qp_solves;
        qp_iterations_max = std::max<uint64_t>(qp_iterations_max, static_cast<uint64_t>(out.iterations));
        carry_out(machine.ReportQp(st == wbc::QpStatus::kOptimal), c.now_ns);
      }

      if (wbc::QpInCharge(machine.mode())) {
        cmd.mode = ipc::LegCommandMode::kActive;
        cmd.source = 2;
        for (int j = 0; j < 12; ++j) {
          cmd.q[j] = state.q[j];
          cmd.dq[j] = static_cast<float>(state.dq[j] + out.acceleration(6 + j) * ctx.exact_period_ns() * 1e-9);
          cmd.kp[j] = 0.0f;
          cmd.kd[j] = static_cast<float>(joint_kd);
          cmd.tau[j] = static_cast<float>(out.torque(j));
        }
        arm_cmd.mode = ipc::ArmCommandMode::kTorque;
        for (int j = 0; j < 4; ++j) arm_cmd.tau[j] = static_cast<float>(arm_torque(j));
      } else {
        stand.Step(c.now_ns, state, fa == ipc::Freshness::kFresh ? arm.q : nullptr, &cmd);
        arm_cmd.mode = ipc::ArmCommandMode::kHold;
      }
      // The gripper: the reference's 0 (open) … 1 (closed) as the finger servos' target angle, 0 … 1.51 rad (the
      // proximal finger range, kinova.md §1.7). Without a fresh reference the fingers keep their last target (NaN).
      if (reference_in.Check(c.now_ns, Ns(plan_hold_ms), &reference) == ipc::Freshness::kFresh &&
          std::isfinite(reference.gripper))
        for (auto& f : arm_cmd.finger_target) f = static_cast<float>(std::clamp(reference.gripper, 0.0, 1.0) * 1.51);
      legs_out.Publish(cmd, c.now_ns);
      arm_out.Publish(arm_cmd, c.now_ns);

      // Mode changes are logged with the plan's age (ms) and the QP failures in a row; while tracking, the output
      // errors every 0.5 s (a coarse trace for the stack log; the recorder has everything).
      const wbc::WbcMode mode = machine.mode();
      if (mode != logged_mode) {
        const bool warn = mode == wbc::WbcMode::kSafeStance || mode == wbc::WbcMode::kSettling;
        ctx.rtlog().Push(warn ? ipc::LogLevel::kWarn : ipc::LogLevel::kInfo, 1, wbc::ToString(mode),
                         have_plan ? plan_age * 1e-6 : -1.0, machine.qp_failures_in_row(), c.now_ns);
        logged_mode = mode;
      }
      if ((mode == wbc::WbcMode::kTracking || mode == wbc::WbcMode::kPlanHold) &&
          ++trace_counter % 250 == 0) {
        ctx.rtlog().Push(ipc::LogLevel::kDebug, 2, "wbc |com err| m, |rot err| rad", out.com_error.norm(),
                         out.orientation_error.norm(), c.now_ns);
        ctx.rtlog().Push(ipc::LogLevel::kDebug, 3, "wbc qp status, |defect|", static_cast<double>(out.status),
                         out.defect_norm, c.now_ns);
      }

      const wbc::WbcModeCounters& k = machine.counters();
      health.SetCounter(0, qp_solves);
      health.SetCounter(1, k.qp_failures);
      health.SetCounter(2, k.plan_hold_cycles);
      health.SetCounter(3, k.safe_stance_entries);
      health.SetCounter(4, invalid_plans);
      health.SetCounter(5, qp_iterations_max);
      health.SetCounter(6, k.settle_entries);
      health.SetCounter(7, qp_model_dof);
      health.SetStatusText(mode == wbc::WbcMode::kSettling ? "settling: no usable NMPC plan"
                                                           : wbc::ToString(mode));
      return runtime::CycleAction::kContinue;
    });
    machine.Deactivate();
    if (!dump_path.empty()) {
      wbc::WriteInputLog(dump_path, dump);
      std::fprintf(stderr, "locomanip-wbc: wrote %zu cycles of QP inputs to %s\n", dump.size(), dump_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-wbc: %s\n", e.what());
    return 1;
  }
  return 0;
}
