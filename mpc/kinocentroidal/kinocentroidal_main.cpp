// locomanip-nmpc-kinocentroidal: the kino-centroidal baseline NMPC as a process, a drop-in for locomanip-nmpc
// (same options, inputs, rank, rate and output channel; `locomanip run --controller kinocentroidal` selects
// it). Every cycle: "estimate", "arm.state", "reference" → x̂ (centroidal momentum through A_G, trunk pose
// with continuous yaw, arm joints) → KinoFrontEnd::Prepare → Ipopt (warm-started from the shifted solution,
// iteration cap) → ipc::NmpcPlan on "nmpc.plan" in the layout the WBC tracks (plan_output.hpp), valid or not
// (solution.hpp). The WBC tracks the planned trunk and feet as for the decomposition NMPC and the planned arm
// joint trajectory with its joint PD (--arm-pd-config config/kinocentroidal.yaml): the plan carries no arm
// torques.
//
// Deadline and lockstep: as locomanip-nmpc (one period on the wall clock, none on the lockstep clock).
// RT class: the Ipopt solve allocates (as locomanip-nmpc --solver ipopt); the rest of the cycle does not.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/kinocentroidal/front_end.hpp"
#include "locomanip/mpc/kinocentroidal/ipopt_solver.hpp"
#include "locomanip/mpc/kinocentroidal/plan_output.hpp"
#include "locomanip/mpc/robot.hpp"
#include "mpc/process/compute_latency.hpp"
#include "mpc/process/nmpc_command_line.hpp"
#include "mpc/process/nmpc_process_io.hpp"

using namespace locomanip;
namespace kc = mpc::kinocentroidal;

int main(int argc, char** argv) {
  CLI::App app{"locomanip kino-centroidal NMPC (baseline): estimate + arm.state + reference → nmpc.plan"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "nmpc", 60);
  std::string robot_path = model::DefaultRobotDescriptionPath();
  std::string config_path = kc::DefaultKinoConfigPath();
  int max_iterations = -1;
  mpc::NmpcCommandLine common;
  app.add_option("--robot", robot_path, "robot description YAML");
  app.add_option("--nmpc-config", config_path,
                 "kino-centroidal NMPC configuration (config/kinocentroidal.yaml)");
  app.add_option("--max-iterations", max_iterations, "Ipopt iterations per cycle (default: the config's)")
      ->check(CLI::Range(1, 1000));
  mpc::AddNmpcCommandLine(app, common);
  CLI11_PARSE(app, argc, argv);
  if (common.solver == "riccati") {
    std::fprintf(stderr,
                 "locomanip-nmpc-kinocentroidal: --solver riccati: the baseline is solved by Ipopt only "
                 "(expected ipopt or \"\")\n");
    return 2;
  }

  try {
    runtime::ProcessContext ctx(options);
    // The robot as built: the world's identified arm rotor inertia, if it gives one, for plant and model
    // alike.
    const config::WorldSpec world = mpc::LoadWorldSpec(common);
    auto description = model::LoadRobotDescription(robot_path);
    if (const auto& j = world.actuators.arm.controller_armature()) model::SetArmArmature(description, *j);
    const mpc::NmpcRobot robot = mpc::MakeNmpcRobot(description);  // nominal stance, feet, CoM height
    const kc::KinoModel model(description);
    kc::KinoConfig config = kc::LoadKinoConfig(config_path);
    common.ApplyGait(config.gait);
    if (max_iterations > 0) config.ipopt.max_iterations = max_iterations;
    config.ipopt.deadline_ms = common.Deadline(ctx.lockstep(), options.rate_hz);
    // The world's compute latency (lockstep clock only), as locomanip-nmpc.
    const config::ComputeSpec& compute = world.compute;
    const mpc::ComputeLatency latency(compute, compute.kinocentroidal_ipopt, ctx.lockstep(), options.rate_hz);
    latency.Configure(config.ipopt, common.deadline_ms);
    std::fprintf(stderr, "locomanip-nmpc-kinocentroidal: %s\n", latency.Describe().c_str());
    if (config.horizon > ipc::NmpcPlan::kMaxHorizon) throw std::invalid_argument("horizon exceeds NmpcPlan");

    kc::KinoProblem problem(model, config);
    kc::KinoIpoptSolver solver(problem, config.ipopt);
    kc::KinoFrontEnd front_end(model, config, robot.nominal_foot_C);
    const mpc::Dims d = problem.dims();
    mpc::Solution current(d);
    mpc::WarmStartChain warm_start(d, config.sampling_time, common.warm_start_from);  // as locomanip-nmpc

    mpc::NmpcReference default_reference;
    default_reference.height = robot.nominal_com_height;
    default_reference.arm_q = robot.nominal_arm_q;
    mpc::NmpcInputs inputs(ctx.stack(), ctx.health(), common.timeouts, default_reference);
    mpc::NmpcSolveRecord record(ctx.health());  // the health record of locomanip-nmpc (the same names)
    ipc::LatestWriter<ipc::NmpcPlan> plan_out(ctx.stack(), "nmpc.plan");
    auto plan = std::make_unique<ipc::NmpcPlan>();

    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &ctx.health());
    loop.Run([&](const runtime::CycleInfo& c) {
      if (!inputs.Read(c.now_ns)) return runtime::CycleAction::kContinue;
      const ipc::BaseEstimate& est = inputs.estimate();
      const ipc::ArmState& arm = inputs.arm();
      const mpc::NmpcReference& ref = inputs.reference();

      // Measurement: trunk pose and twist, continuous yaw, arm joints next to their reference, contact
      // points.
      kc::KinoMeasurement m;
      m.time = est.sample_stamp_ns * 1e-9;
      m.p = kc::Vec3(est.position[0], est.position[1], est.position[2]);
      m.theta = kc::Vec3(est.rpy[0], est.rpy[1], inputs.yaw());
      m.p_dot = kc::Vec3(est.linear_velocity[0], est.linear_velocity[1], est.linear_velocity[2]);
      m.omega = kc::Vec3(est.angular_velocity_world[0], est.angular_velocity_world[1],
                         est.angular_velocity_world[2]);
      for (int j = 0; j < 4; ++j) {
        m.q(j) = mpc::NearestAngle(arm.q[j], ref.arm_q(j));
        m.qd(j) = arm.dq[j];
      }
      m.feet = inputs.Feet(robot.foot_radius);

      mpc::SolveInfo info;
      const bool prepared = front_end.Prepare(m, ref, problem);
      if (prepared) {
        info = solver.Solve(warm_start.WarmFor(m.time), current);
      } else {
        info.status = mpc::SolveStatus::kNotSolved;
      }
      record.Record(info);
      warm_start.Advance(current, info.valid, m.time);

      mpc::FillPlanHeader(est, config.sampling_time, d.N, info, *plan);
      if (prepared && current.z.allFinite()) kc::FillPlanStages(problem, current, *plan);
      mpc::FillPlanFootholds(front_end.planned_footholds(), front_end.planned_touchdown_time(), m.time,
                             *plan);
      if (!latency.WaitUntilVisible(ctx.clock(), c.now_ns, info)) return runtime::CycleAction::kStop;
      plan_out.Publish(*plan, est.sample_stamp_ns);
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-nmpc-kinocentroidal: %s\n", e.what());
    return 1;
  }
  return 0;
}
