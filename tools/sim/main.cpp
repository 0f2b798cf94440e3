// locomanip-sim: the MuJoCo simulator that speaks the robot's wire protocols (Unitree SDK2 DDS for the Go2, the
// Kinova actuator CAN protocol for the arm), so the drivers run against it exactly as against the hardware.
// `locomanip sim ...` runs it; tools/sim/README.md documents every option.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/sim/simulator.hpp"

int main(int argc, char** argv) {
  using namespace locomanip;
  CLI::App app{"locomanip sim: MuJoCo simulator of the Go2 + Kinova robot on its wire protocols"};
  sim::SimOptions o;
  runtime::AddProcessOptions(app, o.process, "sim", 1000);  // --rate is the physics rate (>= 1000 Hz)

  uint64_t seed = 0;
  double duration = 0, command_timeout_s = 0.05;
  std::string video_size = "640x480";
  app.add_option("--scenario", o.scenario_path, "scenario YAML (config/scenarios/*.yaml); default: flat, standing");
  auto* seed_opt = app.add_option("--seed", seed, "seed for everything random (default: the scenario's, else 0)");
  auto* duration_opt = app.add_option("--duration", duration,
                                      "simulated seconds to run; 0 = until SIGTERM (default: the scenario's "
                                      "duration_s, else until SIGTERM)")
                           ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--world", o.world_path,
      "world YAML (config/worlds/ideal.yaml, realistic.yaml): sensor noise, links, actuator dynamics, "
      "friction draws; default: the ideal world (exact sensing, ideal actuators)");
  std::vector<double> perturbation;
  app.add_option("--initial-perturbation", perturbation,
                 "dx,dy,roll,pitch,yaw (m, rad) added to the scenario's initial base pose (bench terrain "
                 "--repeats: a tiny seeded perturbation per repeat)")
      ->delimiter(',')
      ->expected(5);
  app.add_option("--robot", o.robot_path, "robot description YAML (default: config/robot/go2_kinova.yaml)");
  app.add_option("--dds-domain", o.dds.domain_id, "DDS domain of rt/lowcmd and rt/lowstate (Unitree sim: 1)");
  app.add_option("--dds-interface", o.dds.network_interface, "network interface for DDS (default lo)");
  app.add_option("--go2-driver-name", o.go2_driver_name,
                 "lockstep: the participant whose cycles each send one LowCmd the simulator waits for");
  app.add_option("--lockstep-command-wait", o.lockstep_command_wait_s,
                 "lockstep: wall seconds to wait for the driver's LowCmd after its cycle (then count a timeout)")
      ->check(CLI::PositiveNumber);
  app.add_option("--command-timeout", command_timeout_s,
                 "legs fall to damping when no valid LowCmd arrived for this long (simulated s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--damping-kd", o.damping_kd, "damping gain of the fallback, N·m·s/rad")->check(CLI::NonNegativeNumber);
  app.add_option("--lowstate-every", o.lowstate_every, "publish rt/lowstate every N physics steps")
      ->check(CLI::PositiveNumber);
  app.add_option("--can-link", o.can_link,
                 "stand-in CAN link name shared with the Kinova driver (default arm-<stack>): "
                 "<can-dir>/locomanip-kinova-NAME.{device,master}.sock");
  app.add_option("--can-dir", o.can_dir, "directory of the CAN link sockets");
  app.add_option("--summary-json", o.summary_json, "write the run summary (flat JSON) here at exit");
  app.add_option("--out-dir", o.out_dir,
                 "write DIR/sim_summary.json (when --summary-json is not given) and DIR/series.csv at exit");
  app.add_option("--series-csv", o.series_csv,
                 "write the evaluation time series (50 Hz: command, achieved velocity, pose, NMPC) here at exit "
                 "(default DIR/series.csv with --out-dir)");
  app.add_option("--reference-timeout", o.reference_timeout_s,
                 "evaluation: a `reference` older than this (s, on the stack's clock) counts as a zero command")
      ->check(CLI::PositiveNumber);
  app.add_option("--fall-roll-pitch", o.fall.roll_pitch_rad, "fall when |roll| or |pitch| exceeds this (rad)");
  app.add_option("--fall-height", o.fall.height_m, "fall when the base drops below this (m) after standing");
  app.add_option("--fall-height-armed-above", o.fall.arm_height_m,
                 "the height criterion counts once the base has been above this (m)");
  app.add_option("--record-video", o.render.video_path, "render offscreen to this video file (ffmpeg)");
  app.add_option("--record-frames", o.render.frames_dir, "render offscreen to PNG frames in this directory");
  app.add_option("--video-fps", o.render.fps, "frames per simulated second")->check(CLI::PositiveNumber);
  app.add_option("--video-size", video_size, "WIDTHxHEIGHT of video and frames");
  app.add_option("--render-backend", o.render.backend, "offscreen GL: auto | egl | osmesa")
      ->check(CLI::IsMember({"auto", "egl", "osmesa"}));
  app.add_flag("--viewer", o.render.viewer, "open a window (needs a display; xvfb-run works)");
  app.add_option("--write-mjcf", o.write_mjcf, "write the scene's MJCF to this file");
  app.add_flag("--quiet", o.quiet, "no start/stop log lines");
  CLI11_PARSE(app, argc, argv);

  if (seed_opt->count()) o.seed = seed;
  if (!perturbation.empty()) {
    for (double v : perturbation) {
      if (!std::isfinite(v)) {
        std::fprintf(stderr, "locomanip-sim: --initial-perturbation: %g is not a finite number\n", v);
        return 2;
      }
    }
    std::copy(perturbation.begin(), perturbation.end(), o.initial_perturbation.begin());
  }
  if (duration_opt->count()) o.duration_s = duration;
  o.command_timeout_ns = static_cast<int64_t>(command_timeout_s * 1e9 + 0.5);
  if (std::sscanf(video_size.c_str(), "%dx%d", &o.render.width, &o.render.height) != 2) {
    std::fprintf(stderr, "locomanip-sim: --video-size %s: expected WIDTHxHEIGHT, e.g. 640x480\n", video_size.c_str());
    return 2;
  }
  o.record = !o.render.video_path.empty() || !o.render.frames_dir.empty() || o.render.viewer;
  if (o.render.viewer && (!o.render.video_path.empty() || !o.render.frames_dir.empty())) {
    std::fprintf(stderr, "locomanip-sim: --viewer cannot be combined with --record-video/--record-frames\n");
    return 2;
  }
  return sim::RunSimulator(o);
}
