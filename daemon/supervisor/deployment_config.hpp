// The deployment configuration the supervisor runs: which processes, how to start them, their rates, real-time
// settings, restart policies, and the supervisor's own safety settings. Loaded from YAML with full validation
// (config/loader). Defaults are stated next to each field; config/sim.yaml and config/robot.yaml are the two
// shipped deployments.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "daemon/runtime/rt_setup.hpp"

namespace locomanip::daemon {

enum class RestartPolicy { kNever, kOnFailure, kAlways };
enum class ClockKind { kWall, kLockstep };
enum class DeploymentMode { kSimulation, kProduction };

struct KeyChannel {
  std::string name;         // latest-value channel, e.g. "go2.state"
  int64_t max_age_ns = 0;   // older than this (on the stack's clock) is a fault
};

struct ProcessConfig {
  std::string name;                     // unique, [a-z0-9-]
  std::string executable;               // absolute, or resolved against the directory of locomanip-supervisor
  std::vector<std::string> args;        // appended after the standard ones (--stack, --name, --clock, ...)
  double rate_hz = 0;                   // nominal loop rate; 0 = not periodic (no rate check)
  int rank = 0;                         // lockstep rank (0 drivers/sensors ... 7)
  bool critical = true;                 // death or hang → FAULT → DAMPING
  // `fault_response: settle`: its fault leaves the leg chain working, so the stack settles before it damps
  // (SETTLING, safety_state_machine.hpp); `damp` (default): the stack damps at once.
  bool settle_on_fault = false;
  bool clock_master = false;            // owns the lockstep clock (the simulator); at most one
  RestartPolicy restart = RestartPolicy::kOnFailure;
  int max_restarts = 3;                 // within restart_window_s, then the process is failed (crash loop)
  double restart_window_s = 60;
  double backoff_s = 0.2;               // first restart delay, doubled each restart, capped at backoff_max_s
  double backoff_max_s = 5;
  runtime::RtSettings rt;               // per-process real-time settings (strict = deployment is production)
  std::vector<KeyChannel> channels;     // channels this process writes that the supervisor watches
};

// The supervisor's black box (black_box.hpp): the last `seconds` of every channel kept in memory and written as an
// MCAP file into `dir` when the stack enters FAULT (and on SIGUSR1). YAML: `supervisor: {black_box: {...}}`.
struct BlackBoxConfig {
  double seconds = 10;                    // history kept before the trigger; 0 disables the black box
  double after_s = 1;                     // kept recording this long after the trigger (the reaction to the fault)
  std::string dir = "/tmp/locomanip-blackbox";  // created if missing; relative: to the supervisor's working dir
  double max_mb = 64;                     // bound of the preallocated history (MB = 1e6 bytes), all channels
  int ring_messages = 4096;               // history slots per ring channel (log.*); latest channels: seconds·rate
  int keep = 20;                          // black-box files of this stack kept in dir (oldest deleted)
  int zstd_level = 3;
};

struct SupervisorConfig {
  double rate_hz = 100;                 // supervisor loop
  double startup_timeout_s = 20;        // all processes must report running within this
  double hang_timeout_s = 0.5;          // heartbeat not advancing this long (wall) → hung
  double rate_tolerance = 0.25;         // achieved rate outside nominal·(1 ± tol) → hung
  double rate_grace_s = 2;              // rate checks start this long after a process came up
  bool auto_arm = false;                // STANDBY → ARMED without an operator (simulation)
  double arm_to_run_s = 0.2;            // ARMED → RUNNING after this long healthy
  bool rearm_after_fault = false;       // leave DAMPING by itself once the fault is gone (never on the robot)
  double stop_timeout_s = 5;            // SIGTERM → SIGKILL for children at shutdown
  double evict_after_s = 1.5;           // lockstep: the clock master skips a participant stalled this long
  double settle_s = 0;                  // SETTLING before DAMPING (the Go2 driver lowers the trunk); 0: never
  BlackBoxConfig black_box;
  runtime::RtSettings rt;
};

struct DeploymentConfig {
  std::string source_path;
  std::string stack = "main";
  DeploymentMode mode = DeploymentMode::kSimulation;
  ClockKind clock = ClockKind::kWall;
  double lockstep_rate_factor = 0;      // lockstep master without a simulator: 0 = as fast as possible
  double lockstep_stop_at_s = 0;        // set by `locomanip run`: the clock master holds time there (0: never)
  double max_clock_skew_ms = 50;        // every process: a stamp further ahead of its clock is not fresh
  SupervisorConfig supervisor;
  std::vector<ProcessConfig> processes;
  // `variables:` of the file (defaults) after --var overrides; ${name} in executable and args is replaced by them.
  std::map<std::string, std::string> variables;
};

using VariableOverrides = std::map<std::string, std::string>;

// Adds the recorder (`locomanip-record`, process "record") to a deployment: non-critical, never restarted (a
// restart would truncate the file), rank 7 on the lockstep clock at the clock master's step rate so that it polls
// every channel after every controller of each instant and the master waits for it before time starts (the
// recording begins at time 0); on the wall clock not periodic for the supervisor (its 1 kHz poll loop has no rate
// check). The deployment file is stored in the recording's metadata. `locomanip run --record FILE` and
// `locomanip supervisor --record FILE` use it; so does a deployment that declares a non-empty variable `record`.
// Throws config::ConfigError if the deployment already has a process named "record" or has 15 processes.
void AddRecorderProcess(DeploymentConfig* config, const std::string& output_path);

// Throws config::ConfigError naming file, line, key path, value and expectation. An override of a variable the
// file does not declare is an error too (a typo must not be ignored).
DeploymentConfig LoadDeploymentConfig(const std::string& path, const VariableOverrides& overrides = {});
DeploymentConfig ParseDeploymentConfig(const std::string& yaml_text, const std::string& pretend_path,
                                       const VariableOverrides& overrides = {});

const char* ToString(ClockKind k);
const char* ToString(RestartPolicy p);

}  // namespace locomanip::daemon
