// The Go2 side of the simulator as Unitree SDK2 sees the robot: subscribes rt/lowcmd and publishes
// rt/lowstate over Cyclone DDS with the drivers/go2 wire layer (types hash-identical to SDK2, CRC, frame
// checks).
//
// LowState is filled as unitree_mujoco does (go2.md §2): motor_state[i].q / dq / tau_est from the jointpos /
// jointvel / actuator-torque sensors in SDK order, ddq from qacc; imu_state.quaternion (w, x, y, z) from the
// framequat of the imu site, gyroscope, accelerometer (includes gravity) and rpy from the quaternion with the
// ZYX formulas; tick = round(t / 1 ms); head FE EF, level_flag 0xFF and the CRC by the writer.
// motor_state[i].mode echoes the last commanded mode. One addition: LowState.reserve (unused by SDK2) carries
// the CRC of the last accepted LowCmd, so a peer can tell which command a state reflects (the benchmark's
// round trip). Another: foot_force = the foot's contact normal force in N, rounded to int16 (the Go2 has foot
// sensors, unitree_mujoco leaves them 0; the real robot's units are not documented, go2.md §1.6): the
// estimator uses it for contact (wbc/estimator/README.md). Not filled (0): bms, power, temperatures,
// wireless_remote.
//
// LowCmd samples go through CheckFrame (CRC, head FE EF, level 0xFF, finite floats); rejected ones are
// counted by kind in the reader's WireCounters and never reach the motors.
//
// World (EnableWorld, never called in the ideal world, which sends the fill above exactly): the sensor
// models of the world's `sensors:` section are applied to what is published —
//   - leg encoders (world/encoder_noise.hpp) on motor_state q / dq (and their _raw copies);
//   - IMU (world/imu_noise.hpp) on gyroscope, accelerometer and the quaternion (the board's attitude
//   estimate),
//     rpy recomputed from the reported quaternion; StepSensors() advances the IMU every physics step;
//   - foot_force: white noise of the configured σ added to the contact normal force;
//   - the link (world/link_model.hpp): each filled sample is lost or arrives after delay + jitter.
//   Publication
//     stays on the step grid: every publication carries the newest sample that has arrived by then (a lost or
//     late one shows as the previous content again, which is what a driver holds), and its tick is the
//     publication instant — the drivers' lockstep protocol waits for tick = now, and the tick of the
//     measurement is what the delay hides from them. Until the first sample arrives, the current one is sent
//     (start-up only).
//
// RT class: construction is setup (throws std::runtime_error naming the domain/interface); Drain,
// WaitForCommands and Publish are noexcept and allocate nothing on our side (Cyclone's write path allocates,
// drivers/go2/README.md).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "config/world/world_spec.hpp"
#include "drivers/go2/dds_link.hpp"
#include "tools/sim/leg_motors.hpp"
#include "tools/sim/physics.hpp"
#include "tools/sim/world/delay_line.hpp"
#include "tools/sim/world/encoder_noise.hpp"
#include "tools/sim/world/imu_noise.hpp"
#include "tools/sim/world/link_model.hpp"

namespace locomanip::sim {

struct DdsBridgeConfig {
  uint32_t domain_id = 1;          // go2.md §1.10: unitree_mujoco and our simulator use domain 1 on "lo"
  std::string network_interface = "lo";
};

class DdsBridge {
 public:
  explicit DdsBridge(const DdsBridgeConfig& config);
  ~DdsBridge();

  // Takes every waiting LowCmd; accepted ones go to `motors` (stamped now_ns). Returns how many were accepted.
  uint32_t Drain(LegMotors* motors, int64_t now_ns) noexcept;
  // Lockstep: waits (wall time, at most `timeout`) until more than `taken_before` samples have been taken in
  // total, draining into `motors` as they come. Returns false on timeout.
  bool WaitForCommands(uint64_t taken_before, std::chrono::nanoseconds timeout, LegMotors* motors,
                       int64_t now_ns) noexcept;
  // Fills and publishes one LowState from the physics state (after Prepare) at simulated time now_ns.
  void Publish(const Physics& physics, const LegMotors& motors, int64_t now_ns) noexcept;

  // Setup: the world's sensor models (see above), seeded from the episode seed; dt_s = the physics step.
  void EnableWorld(const config::SensorSpec& sensors, uint64_t seed, double dt_s);
  // Every physics step (world only): advances the IMU's biases and noise.
  void StepSensors() noexcept;
  // World only: the feet's contact normal forces of the step just taken (Physics::FootNormalForce), N.
  void SetFootForces(const std::array<double, 4>& force_n) noexcept { foot_force_n_ = force_n; }
  const world::LinkCounters* link_counters() const noexcept;

  // Setup: waits (wall time) until a LowState reader and a LowCmd writer are matched, i.e. a driver's DDS
  // endpoints are discovered both ways. Returns false on timeout.
  bool WaitForPeer(std::chrono::milliseconds timeout) const noexcept;

  uint64_t taken() const noexcept { return reader_.counters().taken; }
  const go2::WireCounters& lowcmd_counters() const noexcept { return reader_.counters(); }
  uint64_t lowstate_written() const noexcept { return writer_.written(); }
  uint64_t lowstate_write_errors() const noexcept { return writer_.write_errors(); }
  uint32_t matched_lowcmd_writers() const noexcept { return reader_.matched_writers(); }

 private:
  struct World;  // the sensor models and the link's samples in flight (dds_bridge.cpp)
  void Fill(const Physics& physics, const LegMotors& motors, int64_t now_ns) noexcept;
  void ApplySensors(const Physics& physics) noexcept;
  void SendThroughLink(int64_t now_ns) noexcept;

  go2::Go2DdsParticipant participant_;
  go2::LowCmdReader reader_;
  go2::LowStateWriter writer_;
  go2::LowStateImage state_{};
  uint32_t last_crc_ = 0;
  std::array<double, 4> foot_force_n_{};
  std::unique_ptr<World> world_;  // null in the ideal world
};

}  // namespace locomanip::sim
