// The simulator process: physics (physics.hpp) between the Go2 DDS bridge (dds_bridge.hpp), the Kinova CAN bridge
// (can_bridge.hpp), ground truth (truth.hpp) and optional rendering (render.hpp), on the wall clock or as the
// lockstep clock master. tools/sim/README.md describes the options and the lockstep protocol; main.cpp parses the
// command line into SimOptions.
//
// One step k (t = k·dt, the state x(t) prepared, LowState(t) already published):
//   lockstep:  c0 = driver cycles, n0 = LowCmd samples taken;  AdvanceTo(t) — every participant due at t runs,
//              rank by rank;  if the driver ran (cycles > c0): wait (wall, bounded) until a LowCmd sample beyond n0
//              arrived, else count a timeout
//   both:      drain LowCmd (accepted commands → leg motors), drain the CAN socket → actuator emulator → replies;
//              leg torques from the latest command and x(t); arm torques and finger targets from the emulator;
//              pushes active at t;  mj_step2 → x(t + dt);  mj_step1 (sensors of x(t + dt));
//              publish LowState(t + dt) (tick = round((t + dt)/1 ms)), SimTruth(t + dt), a video frame if due;
//              heartbeat; wall clock: sleep until wall_start + (k + 1)·dt (clock_nanosleep TIMER_ABSTIME)
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/runtime/process_context.hpp"
#include "tools/sim/can_bridge.hpp"
#include "tools/sim/dds_bridge.hpp"
#include "tools/sim/leg_motors.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/truth.hpp"

namespace locomanip::sim {

struct SimOptions {
  runtime::ProcessOptions process;       // --stack --name --clock --rate (= physics rate) ...
  std::string scenario_path;             // empty: flat ground, standing, floating base
  std::optional<uint64_t> seed;          // --seed (else the scenario's, else 0)
  std::optional<double> duration_s;      // --duration (0 = until SIGTERM; absent: the scenario's, else forever)
  std::string robot_path;                // empty: model::DefaultRobotDescriptionPath()
  std::string world_path;  // --world FILE (config/worlds/*.yaml); empty: the built-in ideal world
  // --initial-perturbation: added to the scenario's initial base x, y (m) and roll, pitch, yaw (rad).
  std::array<double, 5> initial_perturbation{};
  DdsBridgeConfig dds;
  std::string go2_driver_name = "go2-driver";
  double lockstep_command_wait_s = 1.0;  // wall-time bound on waiting for the driver's LowCmd in lockstep
  int64_t command_timeout_ns = 50'000'000;
  double damping_kd = 2.0;
  int lowstate_every = 1;                // publish LowState every N physics steps
  std::string can_link;                  // empty: "arm-<stack>"
  std::string can_dir = "/tmp";
  std::string summary_json;              // explicit summary path
  std::string out_dir;                   // → out_dir/sim_summary.json when summary_json is empty, out_dir/series.csv
  std::string series_csv;                // explicit path of the evaluation time series (else out_dir/series.csv)
  double reference_timeout_s = 0.5;      // an older `reference` is a zero command (evaluation.hpp)
  FallCriteria fall;
  RenderConfig render;
  bool record = false;                   // render.video_path / frames_dir / viewer set
  std::string write_mjcf;                // write the scene's MJCF here (inspection)
  bool quiet = false;
};

// Runs the simulator until the duration, SIGTERM/SIGINT or the viewer window closes. Returns the exit status:
// 0 ok, 1 runtime failure (message on stderr), 2 configuration error (scenario, options).
int RunSimulator(const SimOptions& options);

}  // namespace locomanip::sim
