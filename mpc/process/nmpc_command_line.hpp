// The command-line options both NMPC executables share (locomanip-nmpc and locomanip-nmpc-kinocentroidal):
// the contact schedule, the solve deadline and the freshness limits of the inputs. Setup-time code.
#pragma once

#include <CLI/CLI.hpp>

#include <limits>
#include <string>

#include "config/world/world_spec.hpp"
#include "locomanip/mpc/gait.hpp"
#include "mpc/process/nmpc_process_io.hpp"

namespace locomanip::mpc {

struct NmpcCommandLine {
  std::string gait = "stand";                                  // stand | trot
  double gait_start_s = std::numeric_limits<double>::quiet_NaN();  // NaN: the config's gait.start_time
  double deadline_ms = -1.0;  // -1: one period on the wall clock, none on the lockstep clock; 0: none
  NmpcInputs::Timeouts timeouts;
  std::string world_path;  // --world: the world file whose `compute:` model applies on the lockstep clock ("" = none)
  std::string solver;  // --solver: ipopt | riccati; "" = the configuration's (each executable checks its own)
  WarmStartSource warm_start_from = WarmStartSource::kNewestValid;  // --warm-start-from: valid | iterate

  // The gait options applied to a configuration's gait section.
  void ApplyGait(GaitParameters& gait_config) const;
  // The deadline to solve with (ms, 0 = none). On the lockstep clock simulated time waits for the solve, so a
  // wall-clock deadline would only make the run depend on the machine's load (a loaded VM turned 2 % of the
  // solves "late"): none there by default; the iteration cap bounds the solve. On the wall clock: one period.
  double Deadline(bool lockstep, double rate_hz) const;
};

// --gait, --gait-start-s, --deadline-ms, --estimate-timeout-ms, --arm-timeout-ms, --reference-timeout-ms,
// --world, --solver, --warm-start-from.
void AddNmpcCommandLine(CLI::App& app, NmpcCommandLine& options);

// The world of --world (the ideal world when none was given). Throws config::ConfigError.
config::WorldSpec LoadWorldSpec(const NmpcCommandLine& options);

}  // namespace locomanip::mpc
