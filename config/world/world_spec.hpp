// The world the stack is tested in: what the simulator and the lockstep clock do to the controllers beyond
// the physics of the scenario. One YAML file (config/worlds/<preset>.yaml, `locomanip run --world
// ideal|realistic|FILE`) read by every process that models a part of it:
//   - compute:   the lockstep clock's compute latency per process (mpc/process, wbc/whole_body): an output
//   computed
//                at simulated time t becomes visible at t + d, d from a deterministic model of the solve;
//   - sensors:   IMU noise and bias drift, joint encoder quantisation and noise, foot-force noise, the
//   LowState
//                link's delay, jitter and loss (the simulator, tools/sim/);
//   - actuators: Go2 motor torque–speed envelope, torque response lag and command delay; Kinova joint
//   armature and
//                torque limits (the simulator);
//   - terrain:   per-episode friction draws for the ground and each block (the simulator; the controllers
//   keep
//                their nominal μ).
// Every random draw is seeded from the episode seed and a per-model salt, so a lockstep run stays
// reproducible. The `ideal` preset turns every model off and reproduces the pre-world results bit for bit.
//
// Errors: config::ConfigError naming file, line, key path, value and expectation; unknown keys are errors.
// RT class: setup only (allocates).
#pragma once

#include <cstdint>

#include <array>
#include <optional>
#include <string>

namespace locomanip::config {

enum class LatencyMode : uint8_t {
  kNone,      // outputs are visible at the cycle's own time (the lockstep clock waits for every solve)
  kModelled,  // d = cpu_scale · (constant_ms + per_iteration_ms · iterations): deterministic given the
              // iterates
  kMeasured,  // d = the cycle's own measured solve time (exploration only: not deterministic)
};

// One process's compute-time model, calibrated with `locomanip bench nmpc` (or bench wbc) on a machine class.
struct LatencyModel {
  double constant_ms = 0.0;
  double per_iteration_ms = 0.0;
  // Modelled latency of a solve that took `iterations` iterations (before the cpu_scale of ComputeSpec).
  double Ms(int iterations) const noexcept { return constant_ms + per_iteration_ms * iterations; }
};

struct ComputeSpec {
  LatencyMode mode = LatencyMode::kNone;
  std::string machine_class;  // where the models were calibrated (e.g. "2-vCPU AMD EPYC VM (build machine)")
  // Restates every model for another machine class: its measured median over ours (the paper's i9-12900F ran
  // Ipopt on this problem at 13–14 ms median, config/worlds/README.md).
  double cpu_scale = 1.0;
  LatencyModel decomposition_riccati;  // locomanip-nmpc, solver riccati
  LatencyModel decomposition_ipopt;    // locomanip-nmpc, solver ipopt
  LatencyModel kinocentroidal_ipopt;   // locomanip-nmpc-kinocentroidal
  LatencyModel wbc;                    // locomanip-wbc (iterations = QP active-set changes)
  // The solve deadline on the lockstep clock with a latency model: one period (as on the wall clock) when
  // true.
  bool deadline_one_period = true;
  bool enabled() const noexcept { return mode != LatencyMode::kNone; }
};

// IMU white noise and bias random walk (continuous-time densities, discretised by the simulator at its step).
struct ImuSpec {
  double gyro_noise_density = 0.0;      // rad/s/√Hz
  double gyro_bias_random_walk = 0.0;   // rad/s²/√Hz
  double gyro_bias_initial = 0.0;       // rad/s, standard deviation of the bias at t = 0
  double accel_noise_density = 0.0;     // m/s²/√Hz
  double accel_bias_random_walk = 0.0;  // m/s³/√Hz
  double accel_bias_initial = 0.0;      // m/s², standard deviation of the bias at t = 0
  bool enabled() const noexcept {
    return gyro_noise_density > 0 || gyro_bias_random_walk > 0 || gyro_bias_initial > 0 ||
           accel_noise_density > 0 || accel_bias_random_walk > 0 || accel_bias_initial > 0;
  }
};

struct EncoderSpec {
  double resolution_rad = 0.0;        // quantisation step of the joint position (0: none)
  double noise_rad = 0.0;             // white noise standard deviation on the position
  double velocity_noise_rad_s = 0.0;  // white noise standard deviation on the reported velocity
  bool enabled() const noexcept { return resolution_rad > 0 || noise_rad > 0 || velocity_noise_rad_s > 0; }
};

struct LinkSpec {  // the robot state's way to the driver (LowState over Ethernet; the arm's feedback frames)
  double delay_ms = 0.0;
  double jitter_ms = 0.0;         // uniform in [0, jitter_ms] added to delay_ms, order preserved
  double loss_probability = 0.0;  // each sample dropped independently
  // `outage_s: [from, to]`: the cable cut in [from, to) of simulated time, both ways: nothing is sent to the
  // driver and nothing it sends arrives (the fault bench's link cuts, tools/bench/README.md). -1: none. On
  // the lockstep clock a cut LowState link stalls the Go2 driver's lockstep wait: use it on the wall clock.
  double outage_from_s = -1.0, outage_to_s = -1.0;
  bool has_outage() const noexcept { return outage_to_s > outage_from_s && outage_from_s >= 0; }
  bool InOutage(int64_t now_ns) const noexcept {
    const double t = static_cast<double>(now_ns) * 1e-9;
    return has_outage() && t >= outage_from_s && t < outage_to_s;
  }
  bool enabled() const noexcept {
    return delay_ms > 0 || jitter_ms > 0 || loss_probability > 0 || has_outage();
  }
};

struct SensorSpec {
  ImuSpec imu;
  EncoderSpec leg_encoders;
  EncoderSpec arm_encoders;
  double foot_force_noise =
      0.0;  // standard deviation, in the sensor's own units (LowState.foot_force counts)
  LinkSpec lowstate_link;
  LinkSpec arm_link;
};

struct Go2ActuatorSpec {
  // τ limited by the envelope |τ| ≤ τ_peak · clamp((ω_max − |ω|) / (ω_max − ω_knee), 0, 1) in the motoring
  // quadrant (peak torque and velocity limit from the robot description, knee speed as a fraction of ω_max).
  bool torque_speed_envelope = false;
  double envelope_knee_fraction = 1.0;   // ω_knee / ω_max: full torque up to here (1 = a plain clamp)
  double torque_time_constant_ms = 0.0;  // first-order response of the delivered torque (0: instantaneous)
  double command_delay_ms = 0.0;         // an accepted LowCmd acts this much later
  bool enabled() const noexcept {
    return torque_speed_envelope || torque_time_constant_ms > 0 || command_delay_ms > 0;
  }
};

struct ArmActuatorSpec {
  // Reflected rotor inertia per joint, kg·m² (absent: the robot description's armature, today's 4/4/4/2).
  std::optional<std::array<double, 4>> armature;
  // What the controllers' models assume, when it differs from the arm as built (absent: `armature`): on
  // hardware the rotor inertia is identified, never known exactly, so the robustness sweep varies the plant's
  // armature against a fixed model. The simulator ignores it.
  std::optional<std::array<double, 4>> model_armature;
  double command_delay_ms = 0.0;
  // The armature the controllers load: model_armature, else armature, else none (the description's).
  const std::optional<std::array<double, 4>>& controller_armature() const noexcept {
    return model_armature ? model_armature : armature;
  }
};

struct ActuatorSpec {
  Go2ActuatorSpec go2;
  ArmActuatorSpec arm;
};

struct TerrainWorldSpec {
  // Per episode: ground μ and each block's μ drawn from U(lo, hi) (absent: the scenario's one friction).
  std::optional<std::array<double, 2>> friction_range;
};

struct WorldSpec {
  std::string source;  // file it came from ("" = built-in ideal)
  std::string name = "ideal";
  ComputeSpec compute;
  SensorSpec sensors;
  ActuatorSpec actuators;
  TerrainWorldSpec terrain;
  bool ideal() const noexcept;  // every model off
};

// Reads and validates a world file. Throws config::ConfigError.
WorldSpec LoadWorld(const std::string& path);
WorldSpec ParseWorld(const std::string& yaml_text, const std::string& source_name);
// "ideal" | "realistic" → <config_dir>/worlds/<name>.yaml; anything else is a path, returned as is.
std::string WorldPath(const std::string& name_or_path, const std::string& config_dir);
const char* ToString(LatencyMode mode) noexcept;

}  // namespace locomanip::config
