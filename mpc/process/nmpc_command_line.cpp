#include "mpc/process/nmpc_command_line.hpp"

#include <cmath>
#include <map>

namespace locomanip::mpc {

void NmpcCommandLine::ApplyGait(GaitParameters& gait_config) const {
  gait_config.type = gait == "trot" ? GaitType::kTrot : GaitType::kStand;
  if (std::isfinite(gait_start_s)) gait_config.start_time = gait_start_s;
}

double NmpcCommandLine::Deadline(bool lockstep, double rate_hz) const {
  if (deadline_ms >= 0.0) return deadline_ms;
  return lockstep ? 0.0 : 1e3 / rate_hz;
}

void AddNmpcCommandLine(CLI::App& app, NmpcCommandLine& options) {
  app.add_option("--gait", options.gait, "contact schedule: stand | trot")
      ->check(CLI::IsMember({"stand", "trot"}));
  app.add_option(
      "--gait-start-s", options.gait_start_s,
      "clock time (s) the trot starts at, all feet standing before (default: the config's gait.start_time)");
  app.add_option(
      "--deadline-ms", options.deadline_ms,
      "solve deadline, wall ms (-1: one period on the wall clock, none on the lockstep clock; 0: none)");
  app.add_option("--estimate-timeout-ms", options.timeouts.estimate_ms, "estimate older than this: no solve");
  app.add_option("--arm-timeout-ms", options.timeouts.arm_ms, "arm.state older than this: no solve");
  app.add_option("--reference-timeout-ms", options.timeouts.reference_ms,
                 "reference older than this: default reference");
  // Both executables take --solver so that one deployment line starts either (config/sim.yaml's nmpc_solver).
  app.add_option(
         "--solver", options.solver,
         "NMPC solver: ipopt | riccati (the kino-centroidal baseline: ipopt only); \"\" = the config's")
      ->check(CLI::IsMember({"", "ipopt", "riccati"}));
  const std::map<std::string, WarmStartSource> sources{{"valid", WarmStartSource::kNewestValid},
                                                       {"iterate", WarmStartSource::kNewestIterate}};
  app.add_option(
         "--warm-start-from", options.warm_start_from,
         "what seeds the next solve: valid (the newest valid solution, shifted) | iterate (the newest "
         "finite iterate, valid or not: real-time iterations; mpc/process/nmpc_process_io.hpp)")
      ->transform(CLI::CheckedTransformer(sources, CLI::ignore_case));
  app.add_option("--world", options.world_path,
                 "world file (config/worlds/*.yaml): its compute-latency model applies on the lockstep clock");
}

config::WorldSpec LoadWorldSpec(const NmpcCommandLine& options) {
  if (options.world_path.empty()) return {};
  return config::LoadWorld(options.world_path);
}

}  // namespace locomanip::mpc
