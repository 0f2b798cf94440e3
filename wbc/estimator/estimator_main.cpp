// locomanip-estimator: the base state estimator as a process (500 Hz, lockstep rank 1). Reads go2.state, runs
// the Cheetah 3 linear KF (base_estimator.hpp) with the contact schedule and the foot force sensors — all
// feet in stance (standing, default) or the NMPC's trot schedule (mpc/gait.hpp, timing from config/nmpc.yaml
// so that both processes agree) with
// `--gait trot` — and publishes ipc::BaseEstimate on "estimate" for every new Go2 sample. On the wall clock
// each cycle starts when a new go2.state arrives (daemon/runtime/chain_stage.hpp).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "daemon/runtime/chain_stage.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/gait.hpp"
#include "wbc/estimator/base_estimator.hpp"

int main(int argc, char** argv) {
  using namespace locomanip;
  CLI::App app{"locomanip base state estimator: IMU + leg kinematics + contact schedule → estimate"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "estimator", 500);
  std::string robot = model::DefaultRobotDescriptionPath();
  std::string nmpc_config = mpc::DefaultNmpcConfigPath();
  std::string gait = "stand";
  double state_timeout_ms = 20;
  app.add_option("--robot", robot, "robot description YAML");
  app.add_option("--nmpc-config", nmpc_config, "NMPC configuration (gait timing of --gait trot)");
  app.add_option("--gait", gait, "contact schedule: stand (all feet in stance) | trot (mpc/gait.hpp)")
      ->check(CLI::IsMember({"stand", "trot"}));
  app.add_option("--state-timeout-ms", state_timeout_ms, "go2.state older than this is not used");
  double chain_wait_us = 500;
  app.add_option(
         "--chain-wait-us", chain_wait_us,
         "wall clock, --follow-input=false: wait until at most this long after the due time for this "
         "period's go2.state (daemon/runtime/chain_wait.hpp; 0: no wait; the lockstep clock never waits)")
      ->check(CLI::Range(0.0, 1e4));
  runtime::ChainStageOptions stage;
  runtime::AddChainStageOptions(app, stage, "a new go2.state");
  double gait_start_s = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--gait-start-s", gait_start_s,
                 "clock time (s) the trot starts at, all feet standing before (default: the config's gait.start_time)");
  // On by default: the Go2 has foot force sensors and the simulator fills LowState.foot_force in every world.
  std::string foot_force = "on";
  std::vector<double> force_trust = {wbc::EstimatorOptions{}.force_zero_trust,
                                     wbc::EstimatorOptions{}.force_full_trust};
  app.add_option("--foot-force-contact", foot_force,
                 "cut the trust of a scheduled stance foot that its foot force sensor says is unloaded")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option(
         "--foot-force-trust", force_trust,
         "LowState.foot_force readings (sensor units) of zero and of full trust; calibrate on the robot")
      ->expected(2)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    runtime::ProcessContext ctx(options);
    const auto description = model::LoadRobotDescription(robot);
    wbc::Estimator estimator;
    wbc::EstimatorOptions estimator_options;
    estimator_options.foot_force_contact = foot_force == "on";
    estimator_options.force_zero_trust = force_trust[0];
    estimator_options.force_full_trust = force_trust[1];
    estimator.Configure(model::BuildRobotModel(description), estimator_options);
    mpc::GaitParameters gait_parameters = mpc::LoadNmpcConfig(nmpc_config).gait;
    gait_parameters.type = gait == "trot" ? mpc::GaitType::kTrot : mpc::GaitType::kStand;
    if (std::isfinite(gait_start_s)) gait_parameters.start_time = gait_start_s;
    const mpc::GaitSchedule schedule(gait_parameters);
    const bool trot = gait_parameters.type == mpc::GaitType::kTrot;

    ipc::LatestReader<ipc::Go2State> state_in(ctx.stack(), "go2.state");
    ipc::LatestWriter<ipc::BaseEstimate> estimate_out(ctx.stack(), "estimate");
    const int64_t state_timeout = static_cast<int64_t>(state_timeout_ms * 1e6);

    auto& health = ctx.health();
    health.DeclareInput(0, "go2.state");
    health.DeclareCounter(0, "updates");
    health.DeclareCounter(1, "invalid_inputs");
    health.DeclareCounter(2, "divergences");
    health.DeclareCounter(3, "predict_only");
    health.DeclareCounter(4, "rejected_measurements");
    health.DeclareCounter(5, "stale_cycles");
    uint64_t stale_cycles = 0;
    ipc::Go2State state{};
    ipc::BaseEstimate msg{};
    uint64_t last_seq = 0;
    int64_t last_stamp = -1;

    runtime::ChainInput input(
        state_in, &state, [&](const ipc::Go2State& s) { return s.header.seq != last_seq; },
        runtime::GridWaitNs(ctx, stage, chain_wait_us));

    ctx.Ready();
    runtime::RunChainStage(ctx, stage, &health, input, [&](const runtime::CycleInfo& c) {
      input.WaitOnGrid(c.due_ns);
      const ipc::Freshness fs = state_in.Check(c.now_ns, state_timeout, &state);
      health.SetInput(0, fs, fs == ipc::Freshness::kNoData ? -1 : c.now_ns - state.header.stamp_ns);
      if (fs != ipc::Freshness::kFresh) {
        // Nothing trustworthy to fuse: publish nothing (readers see the estimate age) and start over from
        // kinematics when samples return, keeping the horizontal position.
        ++stale_cycles;
        health.SetCounter(5, stale_cycles);
        if (last_stamp >= 0) estimator.Reset(estimator.estimate().p_WT_W.head<2>());
        last_stamp = -1;
        health.SetStatusText("no fresh go2.state");
        return runtime::CycleAction::kContinue;
      }
      if (state.header.seq == last_seq) return runtime::CycleAction::kContinue;  // no new sample this cycle
      last_seq = state.header.seq;
      const int64_t stamp = state.header.stamp_ns;
      // First sample (or after a gap): dt is one nominal period; the filter initialises from kinematics anyway.
      const double dt = last_stamp >= 0 && stamp > last_stamp ? (stamp - last_stamp) * 1e-9 : ctx.exact_period_ns() * 1e-9;
      last_stamp = stamp;

      wbc::ContactInput contact = wbc::ContactInput::AllStance();
      if (trot) {
        const double t = stamp * 1e-9;
        const mpc::ContactMask mask = schedule.ContactAt(t);
        for (int l = 0; l < 4; ++l) {
          contact.stance[l] = mask[l];
          if (!mask[l]) continue;
          const double phase = (t - schedule.StanceStart(l, t)) / schedule.stance_duration();
          contact.stance_phase[l] = std::isfinite(phase) ? std::clamp(phase, 0.0, 1.0) : 0.5;
        }
      }
      const wbc::EstimatorStatus st = estimator.Update(state, contact, dt);
      estimator.FillMessage(st, stamp, &msg);
      estimate_out.Publish(msg, stamp);  // stamped with the time of the measurement it comes from

      const wbc::EstimatorCounters& k = estimator.counters();
      health.SetCounter(0, k.updates);
      health.SetCounter(1, k.invalid_inputs);
      health.SetCounter(2, k.divergences);
      health.SetCounter(3, k.predict_only);
      health.SetCounter(4, k.rejected_measurements);
      health.SetStatusText(wbc::ToString(st));
      return runtime::CycleAction::kContinue;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-estimator: %s\n", e.what());
    return 1;
  }
  return 0;
}
