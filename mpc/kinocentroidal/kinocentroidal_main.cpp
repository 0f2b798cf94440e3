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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/kinocentroidal/front_end.hpp"
#include "locomanip/mpc/kinocentroidal/ipopt_solver.hpp"
#include "locomanip/mpc/kinocentroidal/plan_output.hpp"
#include "locomanip/mpc/robot.hpp"

namespace {

using namespace locomanip;
namespace kc = mpc::kinocentroidal;

constexpr bool EstimateUsable(uint32_t status) noexcept {
  return status <= 3;
}  // wbc::IsUsable
double Nearest(double q, double near) noexcept {
  return near + std::remainder(q - near, 2.0 * M_PI);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip kino-centroidal NMPC (baseline): estimate + arm.state + reference → nmpc.plan"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "nmpc", 60);
  std::string robot_path = model::DefaultRobotDescriptionPath();
  std::string config_path = kc::DefaultKinoConfigPath();
  std::string gait = "stand";
  double gait_start_s = std::numeric_limits<double>::quiet_NaN();
  int max_iterations = -1;
  double deadline_ms = -1, estimate_timeout_ms = 20, arm_timeout_ms = 20, reference_timeout_ms = 500;
  app.add_option("--robot", robot_path, "robot description YAML");
  app.add_option("--nmpc-config", config_path,
                 "kino-centroidal NMPC configuration (config/kinocentroidal.yaml)");
  app.add_option("--gait", gait, "contact schedule: stand | trot")->check(CLI::IsMember({"stand", "trot"}));
  app.add_option("--gait-start-s", gait_start_s, "clock time (s) the trot starts at (default: the config's)");
  app.add_option("--max-iterations", max_iterations, "Ipopt iterations per cycle (default: the config's)")
      ->check(CLI::Range(1, 1000));
  app.add_option(
      "--deadline-ms", deadline_ms,
      "solve deadline, wall ms (-1: one period on the wall clock, none on the lockstep clock; 0: none)");
  app.add_option("--estimate-timeout-ms", estimate_timeout_ms, "estimate older than this: no solve");
  app.add_option("--arm-timeout-ms", arm_timeout_ms, "arm.state older than this: no solve");
  app.add_option("--reference-timeout-ms", reference_timeout_ms,
                 "reference older than this: default reference");
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    const auto description = model::LoadRobotDescription(robot_path);
    const mpc::NmpcRobot robot = mpc::MakeNmpcRobot(description);  // nominal stance, feet, CoM height
    const kc::KinoModel model(description);
    kc::KinoConfig config = kc::LoadKinoConfig(config_path);
    config.gait.type = gait == "trot" ? mpc::GaitType::kTrot : mpc::GaitType::kStand;
    if (std::isfinite(gait_start_s)) config.gait.start_time = gait_start_s;
    if (max_iterations > 0) config.ipopt.max_iterations = max_iterations;
    if (deadline_ms < 0) deadline_ms = ctx.lockstep() ? 0.0 : 1e3 / options.rate_hz;
    config.ipopt.deadline_ms = deadline_ms;
    if (config.horizon > ipc::NmpcPlan::kMaxHorizon) throw std::invalid_argument("horizon exceeds NmpcPlan");

    kc::KinoProblem problem(model, config);
    kc::KinoIpoptSolver solver(problem, config.ipopt);
    kc::KinoFrontEnd front_end(model, config, robot.nominal_foot_C);
    const mpc::Dims d = problem.dims();
    mpc::Solution current(d), warm(d), scratch(d);
    bool have_warm = false;
    int warm_age = 0;

    ipc::LatestReader<ipc::BaseEstimate> estimate_in(ctx.stack(), "estimate");
    ipc::LatestReader<ipc::ArmState> arm_in(ctx.stack(), "arm.state");
    ipc::LatestReader<ipc::Reference> reference_in(ctx.stack(), "reference");
    ipc::LatestWriter<ipc::NmpcPlan> plan_out(ctx.stack(), "nmpc.plan");
    const auto ns = [](double ms) { return static_cast<int64_t>(ms * 1e6); };

    // The health record of locomanip-nmpc (same names: tools and the supervisor read them alike).
    auto& health = ctx.health();
    health.DeclareInput(0, "estimate");
    health.DeclareInput(1, "arm.state");
    health.DeclareInput(2, "reference");
    const char* counters[] = {"solves",       "invalid_solves", "late_solves",     "iterations_total",
                              "solve_p50_us", "solve_p99_us",   "no_input_cycles", "iterations_max"};
    for (int i = 0; i < 8; ++i) health.DeclareCounter(i, counters[i]);
    uint64_t solves = 0, invalid = 0, late = 0, iterations_total = 0, no_input = 0, iterations_max = 0;
    runtime::CycleStats solve_stats;

    mpc::NmpcReference default_reference;
    default_reference.height = robot.nominal_com_height;
    default_reference.arm_q = robot.nominal_arm_q;
    ipc::BaseEstimate est{};
    ipc::ArmState arm{};
    ipc::Reference ref_msg{};
    auto plan = std::make_unique<ipc::NmpcPlan>();
    double last_yaw = 0.0;
    bool have_yaw = false;
    uint64_t last_estimate_seq = 0;
    char text[64];

    ctx.Ready();
    runtime::PeriodicLoop loop(ctx.clock(), ctx.exact_period_ns(), &health);
    loop.Run([&](const runtime::CycleInfo& c) {
      const ipc::Freshness fe = estimate_in.Check(c.now_ns, ns(estimate_timeout_ms), &est);
      const ipc::Freshness fa = arm_in.Check(c.now_ns, ns(arm_timeout_ms), &arm);
      const ipc::Freshness fr = reference_in.Check(c.now_ns, ns(reference_timeout_ms), &ref_msg);
      const auto age = [&](ipc::Freshness f, const ipc::MsgHeader& h) {
        return f == ipc::Freshness::kNoData ? int64_t{-1} : c.now_ns - h.stamp_ns;
      };
      health.SetInput(0, fe, age(fe, est.header));
      health.SetInput(1, fa, age(fa, arm.header));
      health.SetInput(2, fr, age(fr, ref_msg.header));
      if (fe != ipc::Freshness::kFresh || fa != ipc::Freshness::kFresh || !EstimateUsable(est.status) ||
          est.header.seq == last_estimate_seq) {
        health.SetCounter(6, ++no_input);
        health.SetStatusText(fe != ipc::Freshness::kFresh   ? "no fresh estimate"
                             : fa != ipc::Freshness::kFresh ? "no fresh arm.state"
                                                            : "estimate not usable");
        return runtime::CycleAction::kContinue;
      }
      last_estimate_seq = est.header.seq;

      mpc::NmpcReference ref = default_reference;
      if (fr == ipc::Freshness::kFresh) {
        ref.velocity = mpc::Vec3(ref_msg.velocity[0], ref_msg.velocity[1], 0.0);
        ref.yaw_rate = ref_msg.yaw_rate;
        ref.height = ref_msg.height;
        ref.pitch = ref_msg.pitch;
        for (int j = 0; j < 4; ++j) ref.arm_q(j) = ref_msg.arm_q[j];
      }

      // Measurement: trunk pose and twist, continuous yaw, arm joints next to their reference, contact
      // points.
      kc::KinoMeasurement m;
      m.time = est.sample_stamp_ns * 1e-9;
      double yaw = est.rpy[2];
      if (have_yaw) yaw = Nearest(yaw, last_yaw);
      last_yaw = yaw;
      have_yaw = true;
      m.p = kc::Vec3(est.position[0], est.position[1], est.position[2]);
      m.theta = kc::Vec3(est.rpy[0], est.rpy[1], yaw);
      m.p_dot = kc::Vec3(est.linear_velocity[0], est.linear_velocity[1], est.linear_velocity[2]);
      m.omega = kc::Vec3(est.angular_velocity_world[0], est.angular_velocity_world[1],
                         est.angular_velocity_world[2]);
      for (int j = 0; j < 4; ++j) {
        m.q(j) = Nearest(arm.q[j], ref.arm_q(j));
        m.qd(j) = arm.dq[j];
      }
      for (int l = 0; l < kc::kNumFeet; ++l) {
        m.feet[l] = kc::Vec3(est.foot_position[3 * l], est.foot_position[3 * l + 1],
                             est.foot_position[3 * l + 2] - robot.foot_radius);
      }

      mpc::SolveInfo info;
      const bool prepared = front_end.Prepare(m, ref, problem);
      if (prepared) {
        info = solver.Solve(have_warm ? &warm : nullptr, current);
      } else {
        info.status = mpc::SolveStatus::kNotSolved;
      }
      ++solves;
      if (!info.valid) ++invalid;
      if (info.status == mpc::SolveStatus::kLate) ++late;
      iterations_total += static_cast<uint64_t>(info.iterations);
      iterations_max = std::max<uint64_t>(iterations_max, static_cast<uint64_t>(info.iterations));
      solve_stats.Add(static_cast<float>(info.solve_ms * 1e3));

      // Warm start: as locomanip-nmpc (the new solution shifted; after an invalid one the old one shifted
      // again).
      if (info.valid) {
        mpc::ShiftSolution(current, warm);
        have_warm = true;
        warm_age = 0;
      } else if (have_warm && ++warm_age < d.N) {
        scratch = warm;
        mpc::ShiftSolution(scratch, warm);
      } else {
        have_warm = false;
      }

      *plan = ipc::NmpcPlan{};
      plan->state_stamp_ns = est.sample_stamp_ns;
      plan->sampling_time = config.sampling_time;
      plan->horizon = static_cast<uint32_t>(d.N);
      plan->status = static_cast<uint8_t>(info.status);
      plan->valid = info.valid ? 1 : 0;
      plan->iterations = static_cast<uint16_t>(std::clamp(info.iterations, 0, 65535));
      plan->solve_ms = static_cast<float>(info.solve_ms);
      plan->constraint_violation = static_cast<float>(info.constraint_violation);
      plan->sequence_of_state = static_cast<uint32_t>(est.header.seq);
      if (prepared && current.z.allFinite()) kc::FillPlanStages(problem, current, *plan);
      for (int l = 0; l < kc::kNumFeet; ++l) {
        for (int a = 0; a < 3; ++a) plan->foothold[l][a] = front_end.planned_footholds()[l](a);
        plan->touchdown_time[l] = front_end.planned_touchdown_time()[l] - m.time;
      }
      plan_out.Publish(*plan, est.sample_stamp_ns);

      health.SetCounter(0, solves);
      health.SetCounter(1, invalid);
      health.SetCounter(2, late);
      health.SetCounter(3, iterations_total);
      health.SetCounter(7, iterations_max);
      if (solves % 6 == 1) {
        const runtime::CycleStats::Summary s = solve_stats.Summarise();
        health.SetCounter(4, static_cast<uint64_t>(s.p50_us));
        health.SetCounter(5, static_cast<uint64_t>(s.p99_us));
      }
      std::snprintf(text, sizeof(text), "%s it %d %.1f ms", mpc::ToString(info.status), info.iterations,
                    info.solve_ms);
      health.SetStatusText(text);
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-nmpc-kinocentroidal: %s\n", e.what());
    return 1;
  }
  return 0;
}
