// locomanip-nmpc: the decomposition NMPC as a process (60 Hz, lockstep rank 2). Every cycle: read "estimate"
// (ipc::BaseEstimate), "arm.state" and "reference" (ipc::Reference; absent or stale → stand in place at the
// nominal CoM height with the arm in its carry pose), turn them into the NMPC's state x̂ (SRB CoM, ZYX Euler
// angles with continuous yaw, world ω, arm base from the holonomic constraint, arm joints), prepare the
// problem (NmpcFrontEnd), solve with the configured solver (config/nmpc.yaml "solver": ipopt | riccati;
// --solver overrides) warm-started from the shifted previous solution (max 10 iterations, deadline) and
// publish ipc::NmpcPlan on "nmpc.plan", stamped with the measurement time. A solve that is not valid
// (solution.hpp) is published with valid = 0 and its status, never as valid.
//
// Deadline: on the wall clock one period (a solve that ends later is late: kLate, invalid). On the lockstep
// clock simulated time stands still while the NMPC solves (its turn in rank 2), so a plan is never late in
// simulated time; there is no wall-clock deadline by default (the run must not depend on the machine's load),
// only the iteration cap.
//
// RT class: with Ipopt the solve allocates (Ipopt/MUMPS, accepted for this reference solver, see
// ipopt_solver.hpp); the Riccati solver does not (riccati_solver.hpp); the rest of the cycle does not.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/front_end.hpp"
#include "locomanip/mpc/ipopt_solver.hpp"
#include "locomanip/mpc/riccati_solver.hpp"
#include "locomanip/mpc/robot.hpp"
#include "locomanip/mpc/solution.hpp"
#include "mpc/process/compute_latency.hpp"
#include "mpc/process/nmpc_command_line.hpp"
#include "mpc/process/nmpc_process_io.hpp"

using namespace locomanip;

int main(int argc, char** argv) {
  CLI::App app{"locomanip NMPC: estimate + arm.state + reference → nmpc.plan (decomposition NMPC)"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "nmpc", 60);
  std::string robot_path = model::DefaultRobotDescriptionPath();
  std::string config_path = mpc::DefaultNmpcConfigPath();
  int max_iterations = 10;
  mpc::NmpcCommandLine common;
  app.add_option("--robot", robot_path, "robot description YAML");
  app.add_option("--nmpc-config", config_path, "NMPC configuration (config/nmpc.yaml)");
  app.add_option("--max-iterations", max_iterations, "solver iterations per cycle")
      ->check(CLI::Range(1, 1000));
  mpc::AddNmpcCommandLine(app, common);
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    // The robot as built: the world's identified arm rotor inertia, if it gives one, for plant and model
    // alike.
    const config::WorldSpec world = mpc::LoadWorldSpec(common);
    auto description = model::LoadRobotDescription(robot_path);
    if (const auto& j = world.actuators.arm.controller_armature()) model::SetArmArmature(description, *j);
    const mpc::NmpcRobot robot = mpc::MakeNmpcRobot(description);
    mpc::NmpcConfig config = mpc::LoadNmpcConfig(config_path);
    common.ApplyGait(config.gait);
    if (!common.solver.empty()) {
      config.solver =
          common.solver == "riccati" ? mpc::NmpcSolverType::kRiccati : mpc::NmpcSolverType::kIpopt;
    }
    config.ipopt.max_iterations = max_iterations;
    config.riccati.max_iterations = max_iterations;
    const double deadline_ms = common.Deadline(ctx.lockstep(), options.rate_hz);
    config.ipopt.deadline_ms = deadline_ms;
    config.riccati.deadline_ms = deadline_ms;
    // The world's compute latency (lockstep clock only): the model of the solver in use.
    const config::ComputeSpec& compute = world.compute;
    const mpc::ComputeLatency latency(compute,
                                      config.solver == mpc::NmpcSolverType::kRiccati
                                          ? compute.decomposition_riccati
                                          : compute.decomposition_ipopt,
                                      ctx.lockstep(), options.rate_hz);
    latency.Configure(config.ipopt, common.deadline_ms);
    latency.Configure(config.riccati, common.deadline_ms);
    std::fprintf(stderr, "locomanip-nmpc: %s\n", latency.Describe().c_str());
    if (config.horizon > ipc::NmpcPlan::kMaxHorizon) throw std::invalid_argument("horizon exceeds NmpcPlan");

    mpc::NmpcProblem problem(robot, config);
    // Both solvers exist (Ipopt's construction is cheap); the configured one solves.
    mpc::IpoptNmpcSolver ipopt_solver(problem, config.ipopt);
    mpc::RiccatiNmpcSolver riccati_solver(problem, config.riccati);
    const bool use_riccati = config.solver == mpc::NmpcSolverType::kRiccati;
    mpc::NmpcFrontEnd front_end(robot, config);
    const mpc::Dims d = problem.dims();
    mpc::Solution current(d);
    mpc::WarmStartChain warm_start(d, config.sampling_time, common.warm_start_from);

    mpc::NmpcReference default_reference;
    default_reference.height = robot.nominal_com_height;
    default_reference.arm_q = robot.nominal_arm_q;
    mpc::NmpcInputs inputs(ctx.stack(), ctx.health(), common.timeouts, default_reference);
    mpc::NmpcSolveRecord record(ctx.health());
    ipc::LatestWriter<ipc::NmpcPlan> plan_out(ctx.stack(), "nmpc.plan");
    const mpc::SrbConstants& constants = problem.constants();
    const Eigen::Vector3d p_TC_T = robot.srb_parameters.p_TC_T;
    auto* plan = new ipc::NmpcPlan{};  // 8.9 kB: not on the stack of the loop

    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &ctx.health());
    loop.Run([&](const runtime::CycleInfo& c) {
      if (!inputs.Read(c.now_ns)) return runtime::CycleAction::kContinue;
      const ipc::BaseEstimate& est = inputs.estimate();
      const ipc::ArmState& arm = inputs.arm();
      const mpc::NmpcReference& ref = inputs.reference();

      // Measurement: trunk origin → SRB CoM; continuous yaw; arm joints next to their reference.
      const Eigen::Quaterniond quat(est.quat[0], est.quat[1], est.quat[2], est.quat[3]);
      const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
      const mpc::Vec3 p_T(est.position[0], est.position[1], est.position[2]);
      const mpc::Vec3 v_T(est.linear_velocity[0], est.linear_velocity[1], est.linear_velocity[2]);
      const mpc::Vec3 w(est.angular_velocity_world[0], est.angular_velocity_world[1],
                        est.angular_velocity_world[2]);
      const mpc::Vec3 r_TC = R * p_TC_T;
      Eigen::Vector4d q_s, qd_s;
      for (int j = 0; j < 4; ++j) {
        q_s(j) = mpc::NearestAngle(arm.q[j], ref.arm_q(j));
        qd_s(j) = arm.dq[j];
      }
      mpc::NmpcMeasurement m;
      m.time = est.sample_stamp_ns * 1e-9;
      m.x = mpc::MakeConsistentState(constants, p_T + r_TC, v_T + w.cross(r_TC),
                                     mpc::Vec3(est.rpy[0], est.rpy[1], inputs.yaw()), w, q_s, qd_s);
      m.feet = inputs.Feet(robot.foot_radius);

      mpc::SolveInfo info;
      const bool prepared = front_end.Prepare(m, ref, problem);
      if (prepared) {
        const mpc::Solution* w0 = warm_start.WarmFor(m.time);
        info = use_riccati ? riccati_solver.Solve(w0, current) : ipopt_solver.Solve(w0, current);
      } else {
        info.status = mpc::SolveStatus::kNotSolved;
        info.valid = false;
      }
      record.Record(info);
      warm_start.Advance(current, info.valid, m.time);

      // The plan, valid or not (consumers look at `valid` and `status`).
      mpc::FillPlanHeader(est, config.sampling_time, d.N, info, *plan);
      const bool finite = prepared && current.z.allFinite();
      for (int k = 0; k < d.N; ++k) {
        const mpc::StageParameters& sp = problem.stage(k);
        uint8_t bits = 0;
        for (int l = 0; l < mpc::kNumFeet; ++l) {
          if (sp.contact[l]) bits |= static_cast<uint8_t>(1u << l);
          for (int a = 0; a < 3; ++a) plan->feet[k][l][a] = sp.feet[l](a);
        }
        plan->contact[k] = bits;
        if (finite) {
          for (int i = 0; i < mpc::kNu; ++i) plan->u[k][i] = current.u(k)(i);
        }
      }
      if (finite) {
        for (int k = 0; k <= d.N; ++k) {
          for (int i = 0; i < mpc::kNx; ++i) plan->x[k][i] = current.x(k)(i);
        }
      }
      mpc::FillPlanFootholds(front_end.planned_footholds(), front_end.planned_touchdown_time(), m.time,
                             *plan);
      // The plan becomes visible when the (modelled) solve ends; stamped with the measurement time.
      if (!latency.WaitUntilVisible(ctx.clock(), c.now_ns, info)) return runtime::CycleAction::kStop;
      plan_out.Publish(*plan, est.sample_stamp_ns);
      return runtime::CycleAction::kContinue;
    });
    delete plan;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-nmpc: %s\n", e.what());
    return 1;
  }
  return 0;
}
