// locomanip-wbc: the 500 Hz whole-body controller process of the decomposition stack (lockstep rank 3).
//
// Reads go2.state, arm.state, estimate (locomanip-estimator, rank 1), nmpc.plan (locomanip-nmpc, rank 2),
// reference (gripper) and supervisor.status; writes go2.command (leg torques of the eq. (12) QP) and
// arm.command (the NMPC's arm torques, applied directly). A cycle is wbc::WbcCycle (wbc_cycle.hpp: the mode
// machine's actions and each mode's commands); this file is the glue: options, channels, health and log.
// On the wall clock each cycle starts when the estimate of a new go2.state arrives
// (daemon/runtime/chain_stage.hpp).
//
// RT class: the loop is allocation-free, lock-free and exception-free; set-up throws with a clear message.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "config/world/world_spec.hpp"
#include "daemon/runtime/chain_stage.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "drivers/common/output_gate.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/kinocentroidal/config.hpp"
#include "locomanip/mpc/robot.hpp"
#include "wbc/whole_body/input_log.hpp"
#include "wbc/whole_body/wbc_cycle.hpp"

namespace {

using namespace locomanip;

int64_t Ns(double ms) { return static_cast<int64_t>(ms * 1e6); }

// The options into `cfg` and the plain values around it.
struct WbcOptions {
  std::string robot_path = model::DefaultRobotDescriptionPath();
  std::string nmpc_config_path = mpc::DefaultNmpcConfigPath();
  std::string gait = "trot";
  double gait_start_s = std::numeric_limits<double>::quiet_NaN();
  double state_timeout_ms = 20, estimate_timeout_ms = 20, supervisor_timeout_ms = 200;
  double chain_wait_us = 800;  // wall clock: for the estimate of this period's go2.state (chain_wait.hpp)
  double arm_kp = 0.0, arm_kd = 0.0;
  std::string arm_pd_config, dump_path, world_path, wbc_model = "full", arm_wrench = "plan";
  std::string inject_qp_failure = "none";
  int dump_capacity = 15000;
  wbc::WbcCycleConfig cfg;
  runtime::ChainStageOptions stage;  // wall clock: each cycle starts on a new estimate
};

void AddWbcOptions(CLI::App& app, WbcOptions& o) {
  wbc::WbcCycleConfig& c = o.cfg;
  app.add_option("--robot", o.robot_path, "robot description YAML");
  app.add_option("--nmpc-config", o.nmpc_config_path,
                 "NMPC configuration (gait timing, friction, force bounds)");
  app.add_option("--gait", o.gait, "contact schedule: stand | trot (must match the NMPC's)")
      ->check(CLI::IsMember({"stand", "trot"}));
  app.add_option("--gait-start-s", o.gait_start_s,
                 "clock time (s) the trot starts at (default: the config's)");
  app.add_option("--state-timeout-ms", o.state_timeout_ms, "go2.state / arm.state older than this: damping");
  app.add_option("--estimate-timeout-ms", o.estimate_timeout_ms, "estimate older than this: safe stance");
  app.add_option(
         "--chain-wait-us", o.chain_wait_us,
         "wall clock, --follow-input=false: wait until at most this long after the due time for the "
         "estimate of this period's go2.state (daemon/runtime/chain_wait.hpp; 0: no wait; the lockstep "
         "clock never waits)")
      ->check(CLI::Range(0.0, 1e4));
  runtime::AddChainStageOptions(app, o.stage, "the estimate of a new go2.state");
  app.add_option("--plan-timeout-ms", c.plan_timeout_ms, "newest valid plan older than this: plan-hold");
  app.add_option(
      "--plan-hold-ms", c.plan_hold_ms,
      "track a stale plan at most this long after its stamp, and never beyond its horizon; then settle");
  app.add_option("--max-qp-failures", c.max_qp_failures,
                 "consecutive failed QPs before tracking settles, and (settling, every foot down) before the "
                 "safe stance")
      ->check(CLI::Range(1, 1000));
  app.add_option("--inject-qp-failure", o.inject_qp_failure,
                 "fault injection: none | settling (every QP of the settling mode counts as failed, so the "
                 "force fallback commands the settle; tests and bench faults)")
      ->check(CLI::IsMember({"none", "settling"}))
      ->capture_default_str();
  app.add_option(
         "--settle-time-constant-s", c.settle.time_constant_s,
         "settling without a plan: the trunk's braking time constant (wbc/whole_body/settle_target.hpp)")
      ->check(CLI::Range(0.01, 5.0))
      ->capture_default_str();
  app.add_option("--settle-arm-kp", c.settle_arm_kp,
                 "settling: least arm joint stiffness around the last plan's arm (N·m/rad)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  app.add_option("--settle-arm-kd", c.settle_arm_kd, "settling: least arm joint damping (N·m·s/rad)")
      ->check(CLI::Range(0.0, 1e2))
      ->capture_default_str();
  app.add_option("--resume-after-plans", c.resume_after_plans,
                 "valid plans in a row before the QP takes over again after a settle or the safe stance")
      ->check(CLI::Range(1, 600))
      ->capture_default_str();
  app.add_option("--swing-height", c.swing_height, "swing apex above the higher end point (m)")
      ->check(CLI::Range(0.0, 0.2));
  app.add_option("--late-lift-off-force", c.late_lift_off.force_threshold,
                 "contact feedback: a foot whose swing begins while its LowState foot force exceeds this "
                 "stays a stance foot until it unloads (wbc/whole_body/late_lift_off.hpp; 0: off)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  app.add_option("--late-lift-off-max-fraction", c.late_lift_off.max_swing_fraction,
                 "longest hold, as a fraction of the swing time")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--kp", c.qp.com.kp, "K_P of every output (paper: 400)")->check(CLI::Range(0.0, 1e4));
  app.add_option("--kd", c.qp.com.kd, "K_D of every output (paper: 40)")->check(CLI::Range(0.0, 1e3));
  app.add_option("--gamma-force", c.qp.gamma_force, "γ2, GRF tracking weight (paper: 1e7)");
  app.add_option("--gamma-defect", c.qp.gamma_defect, "γ3, output defect weight (paper: 1e6)");
  app.add_option("--joint-kd", c.joint_kd,
                 "joint damping added by the driver around the QP's joint velocities");
  app.add_option("--arm-kp", o.arm_kp,
                 "arm joint stiffness around the plan's arm state (0: torques only, paper)");
  app.add_option("--arm-kd", o.arm_kd, "arm joint damping around the plan's arm velocities");
  app.add_option(
      "--arm-pd-config", o.arm_pd_config,
      "per-joint arm PD gains from the arm_pd section of this file (config/kinocentroidal.yaml: the "
      "baseline's arm tracking); overrides --arm-kp/--arm-kd; \"\" = none");
  app.add_option("--supervisor-timeout-ms", o.supervisor_timeout_ms,
                 "supervisor.status older than this (wall ms): not armed, as the drivers' gate decides");
  app.add_option(
      "--dump-inputs", o.dump_path,
      "write every tracking cycle's QP inputs to this file at exit (locomanip bench wbc; \"\" = off)");
  app.add_option("--dump-capacity", o.dump_capacity, "cycles kept for --dump-inputs (preallocated)")
      ->check(CLI::Range(1, 1'000'000));
  app.add_option("--world", o.world_path,
                 "world file (config/worlds/*.yaml): the arm's rotor inertia of the robot as built");
  app.add_option(
         "--wbc-model", o.wbc_model,
         "the QP's robot model: full (22 DoF, arm included) | locomotion (18 DoF quadruped, the arm as a "
         "wrench at its mount; wbc/README.md)")
      ->capture_default_str();
  app.add_option(
         "--arm-wrench", o.arm_wrench,
         "--wbc-model locomotion: the arm's wrench on the trunk: plan (the plan's λ_int: decomposition) | "
         "gravity (the arm's weight at its measured joints: the kino-centroidal baseline) | none (ablation)")
      ->capture_default_str();
}

// Set-up: the robot as built, the gait, the NMPC config's friction and force bound, the arm PD.
std::unique_ptr<wbc::WbcCycle> MakeCycle(WbcOptions& o, int64_t period_ns) {
  // The robot as built: the world's identified arm rotor inertia, if it gives one (as locomanip-nmpc).
  auto description = model::LoadRobotDescription(o.robot_path);
  if (!o.world_path.empty()) {
    const config::WorldSpec world = config::LoadWorld(o.world_path);
    if (const auto& j = world.actuators.arm.controller_armature()) model::SetArmArmature(description, *j);
  }
  const mpc::NmpcRobot nmpc_robot = mpc::MakeNmpcRobot(description);
  const mpc::NmpcConfig nmpc_config = mpc::LoadNmpcConfig(o.nmpc_config_path);
  mpc::GaitParameters gait_parameters = nmpc_config.gait;
  gait_parameters.type = o.gait == "trot" ? mpc::GaitType::kTrot : mpc::GaitType::kStand;
  if (std::isfinite(o.gait_start_s)) gait_parameters.start_time = o.gait_start_s;
  wbc::WbcCycleConfig& c = o.cfg;
  c.qp.friction = nmpc_config.friction_coefficient;
  c.qp.fz_max = nmpc_config.max_normal_force;
  c.fallback.friction = nmpc_config.friction_coefficient;
  c.fail_settle_qp = o.inject_qp_failure == "settling";
  // Arm joint PD around the plan's arm state (the kino-centroidal baseline plans no arm torques: Section
  // IV-D).
  c.arm_kp = Eigen::Vector4d::Constant(o.arm_kp);
  c.arm_kd = Eigen::Vector4d::Constant(o.arm_kd);
  if (!o.arm_pd_config.empty()) {
    const mpc::kinocentroidal::ArmPdGains pd = mpc::kinocentroidal::LoadKinoConfig(o.arm_pd_config).arm_pd;
    c.arm_kp = pd.kp;
    c.arm_kd = pd.kd;
  }
  c.dump_capacity = o.dump_path.empty() ? 0 : o.dump_capacity;
  auto cycle =
      std::make_unique<wbc::WbcCycle>(description, mpc::GaitSchedule(gait_parameters),
                                      nmpc_robot.srb_parameters.p_TC_T, nmpc_robot.foot_radius, c, period_ns);
  std::fprintf(stderr, "locomanip-wbc: %s\n", cycle->Describe().c_str());
  if (c.model == wbc::WbcModel::kLocomotion && c.arm_wrench == wbc::ArmWrenchSource::kPlan &&
      !o.arm_pd_config.empty())
    std::fprintf(
        stderr,
        "locomanip-wbc: warning: --arm-wrench plan with --arm-pd-config (the kino-centroidal baseline's "
        "arm PD): that NMPC plans λ_int = 0, so this runs without an arm wrench; --arm-wrench gravity is "
        "the baseline's\n");
  return cycle;
}

void DeclareHealth(runtime::HealthPublisher& health) {
  int i = 0;
  for (const char* input : {"go2.state", "arm.state", "estimate", "nmpc.plan", "supervisor.status"})
    health.DeclareInput(i++, input);
  i = 0;
  // qp_model_dof: 22 with --wbc-model full, 18 with locomotion (wbc_model.hpp).
  for (const char* counter : {"qp_solves", "qp_failures", "plan_hold_cycles", "safe_stance_entries",
                              "invalid_plans_seen", "qp_iterations_max", "settle_entries", "qp_model_dof"})
    health.DeclareCounter(i++, counter);
}

void ReportHealth(const wbc::WbcCycle& cycle, runtime::HealthPublisher& health) {
  const wbc::WbcModeCounters& k = cycle.mode_counters();
  const wbc::WbcCycleCounters& n = cycle.counters();
  const uint64_t values[] = {
      n.qp_solves,     k.qp_failures,       k.plan_hold_cycles, k.safe_stance_entries,
      n.invalid_plans, n.qp_iterations_max, k.settle_entries,   static_cast<uint64_t>(cycle.qp_model_dof())};
  for (int i = 0; i < 8; ++i) health.SetCounter(i, values[i]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "locomanip whole-body controller: NMPC plan + estimate → leg torques (QP, eq. (12)), arm torques"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "wbc", 500);
  WbcOptions o;
  AddWbcOptions(app, o);
  CLI11_PARSE(app, argc, argv);
  try {  // before the process context: a usage error, not a start-up failure
    o.cfg.model = wbc::ParseWbcModel(o.wbc_model);
    o.cfg.arm_wrench = wbc::ParseArmWrenchSource(o.arm_wrench);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "locomanip-wbc: %s\n", e.what());
    return 2;
  }
  o.cfg.qp.orientation = o.cfg.qp.com;
  o.cfg.qp.swing = o.cfg.qp.com;

  try {
    runtime::ProcessContext ctx(options);
    const std::unique_ptr<wbc::WbcCycle> cycle = MakeCycle(o, ctx.exact_period_ns());
    ipc::LatestReader<ipc::Go2State> state_in(ctx.stack(), "go2.state");
    ipc::LatestReader<ipc::ArmState> arm_in(ctx.stack(), "arm.state");
    ipc::LatestReader<ipc::BaseEstimate> estimate_in(ctx.stack(), "estimate");
    ipc::LatestReader<ipc::NmpcPlan> plan_in(ctx.stack(), "nmpc.plan");
    ipc::LatestWriter<ipc::Go2Command> legs_out(ctx.stack(), "go2.command");
    ipc::LatestWriter<ipc::ArmCommand> arm_out(ctx.stack(), "arm.command");
    ipc::LatestReader<ipc::Reference> reference_in(ctx.stack(), "reference");  // the gripper command only
    drivers::SupervisorGate armed(ctx.stack(), static_cast<int64_t>(o.supervisor_timeout_ms * 1e6));
    auto& health = ctx.health();
    DeclareHealth(health);
    wbc::WbcCycleInputs& in = cycle->inputs();

    // `locomanip bench rt`: how old the NMPC plan is when the QP uses it (now − the plan's measurement time).
    runtime::LatencyHistogram* plan_age_at_use =
        ctx.timing() ? &ctx.timing()->DeclareExtra(0, "plan_age_at_use_us") : nullptr;

    int64_t last_estimate_sample = 0;
    runtime::ChainInput input(
        estimate_in, &in.estimate,
        [&](const ipc::BaseEstimate& e) { return e.sample_stamp_ns > last_estimate_sample; },
        runtime::GridWaitNs(ctx, o.stage, o.chain_wait_us));

    ctx.Ready();
    cycle->Activate();
    runtime::RunChainStage(ctx, o.stage, &health, input, [&](const runtime::CycleInfo& c) {
      input.WaitOnGrid(c.due_ns);  // on the grid: the estimate of this period's go2.state
      in.state_freshness = state_in.Check(c.now_ns, Ns(o.state_timeout_ms), &in.state);
      in.arm_freshness = arm_in.Check(c.now_ns, Ns(o.state_timeout_ms), &in.arm);
      in.estimate_freshness = estimate_in.Check(c.now_ns, Ns(o.estimate_timeout_ms), &in.estimate);
      in.plan_freshness = plan_in.Check(c.now_ns, Ns(o.cfg.plan_timeout_ms), cycle->plan_buffer());
      in.reference_freshness = reference_in.Check(c.now_ns, Ns(o.cfg.plan_hold_ms), &in.reference);
      int64_t sup_age = -1;
      ipc::Freshness fsup;
      in.armed = armed.Check(runtime::MonotonicNowNs(), &sup_age, &fsup) == drivers::GateReason::kPass;
      const auto age = [&](ipc::Freshness f, int64_t stamp) {
        return f == ipc::Freshness::kNoData ? -1 : c.now_ns - stamp;
      };
      // Read before Step: plan_buffer() may be swapped with the kept plan during the cycle.
      const int64_t plan_age = age(in.plan_freshness, cycle->plan_buffer()->header.stamp_ns);
      wbc::WbcCycleOutput& r = cycle->Step(c.now_ns);
      last_estimate_sample = in.estimate.sample_stamp_ns;
      health.SetInput(0, in.state_freshness, age(in.state_freshness, in.state.header.stamp_ns));
      health.SetInput(1, r.arm_freshness, age(r.arm_freshness, in.arm.header.stamp_ns));
      health.SetInput(2, in.estimate_freshness, age(in.estimate_freshness, in.estimate.header.stamp_ns));
      health.SetInput(3, in.plan_freshness, plan_age);
      health.SetInput(4, fsup, sup_age);
      legs_out.Publish(r.legs, c.now_ns);
      arm_out.Publish(r.arm, c.now_ns);
      if (plan_age_at_use && r.legs.plan_stamp_ns > 0)
        plan_age_at_use->Add(static_cast<double>(c.now_ns - r.legs.plan_stamp_ns) * 1e-3);
      if (r.mode_changed) {
        const bool warn = r.mode == wbc::WbcMode::kSafeStance || r.mode == wbc::WbcMode::kSettling;
        ctx.rtlog().Push(warn ? ipc::LogLevel::kWarn : ipc::LogLevel::kInfo, 1, wbc::ToString(r.mode),
                         r.plan_age_ms, r.qp_failures_in_row, c.now_ns);
      }
      if (r.trace) {
        const wbc::WbcOutput& out = cycle->qp_output();
        ctx.rtlog().Push(ipc::LogLevel::kDebug, 2, "wbc |com err| m, |rot err| rad", out.com_error.norm(),
                         out.orientation_error.norm(), c.now_ns);
        ctx.rtlog().Push(ipc::LogLevel::kDebug, 3, "wbc qp status, |defect|", static_cast<double>(out.status),
                         out.defect_norm, c.now_ns);
      }
      ReportHealth(*cycle, health);
      health.SetStatusText(r.status_text);
      return runtime::CycleAction::kContinue;
    });
    cycle->Deactivate();
    const wbc::WbcModeCounters& k = cycle->mode_counters();
    std::fprintf(
        stderr,
        "locomanip-wbc: %llu QP failures, %llu settle entries, %llu force-fallback cycles, %llu safe-stance "
        "entries, %llu late lift-offs\n",
        static_cast<unsigned long long>(k.qp_failures), static_cast<unsigned long long>(k.settle_entries),
        static_cast<unsigned long long>(k.fallback_cycles),
        static_cast<unsigned long long>(k.safe_stance_entries),
        static_cast<unsigned long long>(cycle->counters().late_lift_offs));
    if (!o.dump_path.empty()) {
      wbc::WriteInputLog(o.dump_path, cycle->dump());
      std::fprintf(stderr, "locomanip-wbc: wrote %zu cycles of QP inputs to %s\n", cycle->dump().size(),
                   o.dump_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-wbc: %s\n", e.what());
    return 1;
  }
  return 0;
}
