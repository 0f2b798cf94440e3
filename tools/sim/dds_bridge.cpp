#include "tools/sim/dds_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "daemon/runtime/clock.hpp"

namespace locomanip::sim {
namespace {

go2::Go2DdsConfig ToDds(const DdsBridgeConfig& c) {
  go2::Go2DdsConfig d;
  d.domain_id = c.domain_id;
  d.network_interface = c.network_interface;
  return d;
}

// ZYX Euler angles from a w, x, y, z quaternion (go2.md §2); asin's argument clamped against rounding past
// ±1.
void Rpy(const double* q, float* rpy) noexcept {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  rpy[0] = static_cast<float>(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)));
  rpy[1] = static_cast<float>(std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)));
  rpy[2] = static_cast<float>(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)));
}

// A force in N as the int16 LowState.foot_force carries it (rounded, saturated).
int16_t FootForceCounts(double force_n) noexcept {
  constexpr double kMax = std::numeric_limits<int16_t>::max();
  return static_cast<int16_t>(std::lround(std::clamp(force_n, -kMax, kMax)));
}

}  // namespace

// 256 samples in flight: a 100 ms delay (the loader's bound) at one sample per 1 ms step needs 101.
struct DdsBridge::World {
  std::optional<world::ImuNoise> imu;
  std::optional<world::EncoderNoise> encoders;
  std::optional<world::WorldRng> foot_rng;
  double foot_force_noise = 0.0;
  std::optional<world::LinkModel> link;
  world::DelayLine<go2::LowStateImage, 256> in_flight;
  go2::LowStateImage delivered{};
  bool has_delivered = false;
  go2::LowStateImage out{};
};

DdsBridge::DdsBridge(const DdsBridgeConfig& config) : participant_(ToDds(config)), reader_(participant_),
                                                       writer_(participant_) {}
DdsBridge::~DdsBridge() = default;

void DdsBridge::EnableWorld(const config::SensorSpec& sensors, uint64_t seed, double dt_s) {
  world_ = std::make_unique<World>();
  if (sensors.imu.enabled()) world_->imu.emplace(sensors.imu, dt_s, seed);
  if (sensors.leg_encoders.enabled())
    world_->encoders.emplace(sensors.leg_encoders, seed, world::Salt::kLegEncoders);
  if (sensors.foot_force_noise > 0) {
    world_->foot_rng.emplace(seed, world::Salt::kFootForce);
    world_->foot_force_noise = sensors.foot_force_noise;
  }
  if (sensors.lowstate_link.enabled())
    world_->link.emplace(sensors.lowstate_link, seed, world::Salt::kLowStateLink);
}

void DdsBridge::StepSensors() noexcept {
  if (world_ && world_->imu) world_->imu->Step();
}

const world::LinkCounters* DdsBridge::link_counters() const noexcept {
  return world_ && world_->link ? &world_->link->counters() : nullptr;
}

uint32_t DdsBridge::Drain(LegMotors* motors, int64_t now_ns) noexcept {
  // A cut cable (the world's lowstate_link.outage_s) cuts both ways: what the driver sends is lost too, and
  // the motors' own command watchdog takes over as on the robot.
  const bool cut = world_ && world_->link && world_->link->spec().InOutage(now_ns);
  return reader_.TakeEach([&](const go2::LowCmdImage& cmd) {
    if (cut) return;
    motors->Accept(cmd, now_ns);
    last_crc_ = cmd.crc;
  });
}

bool DdsBridge::WaitForCommands(uint64_t taken_before, std::chrono::nanoseconds timeout, LegMotors* motors,
                                int64_t now_ns) noexcept {
  const int64_t deadline = runtime::MonotonicNowNs() + timeout.count();
  for (;;) {
    Drain(motors, now_ns);
    if (taken() > taken_before) return true;
    const int64_t left = deadline - runtime::MonotonicNowNs();
    if (left <= 0) return false;
    reader_.WaitForData(std::chrono::nanoseconds(left));
  }
}

bool DdsBridge::WaitForPeer(std::chrono::milliseconds timeout) const noexcept {
  const auto start = std::chrono::steady_clock::now();
  if (!writer_.WaitForReaders(1, timeout)) return false;
  const auto left = timeout - std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
  return reader_.WaitForWriters(1, std::max(left, std::chrono::milliseconds(0)));
}

void DdsBridge::Publish(const Physics& physics, const LegMotors& motors, int64_t now_ns) noexcept {
  Fill(physics, motors, now_ns);
  if (!world_) {
    writer_.Write(state_);  // stamps head FE EF, level 0xFF, zero padding, CRC
    return;
  }
  ApplySensors(physics);
  if (world_->link) {
    SendThroughLink(now_ns);
  } else {
    writer_.Write(state_);
  }
}

void DdsBridge::Fill(const Physics& physics, const LegMotors& motors, int64_t now_ns) noexcept {
  go2::LowStateImage& s = state_;
  const mjData* d = physics.data();
  for (int i = 0; i < kLegs; ++i) {
    go2::MotorStateImage& m = s.motor_state[i];
    m.mode = motors.has_command() ? motors.mode(i) : 0;
    m.q = static_cast<float>(physics.leg_q(i));
    m.dq = static_cast<float>(physics.leg_dq(i));
    m.ddq = static_cast<float>(d->qacc[model::kLegDof[i]]);
    m.tau_est = static_cast<float>(physics.leg_tau(i));
    m.q_raw = m.q;
    m.dq_raw = m.dq;
    m.ddq_raw = m.ddq;
  }
  const double* q = physics.imu_quat();
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  go2::IMUStateImage& imu = s.imu_state;
  for (int i = 0; i < 4; ++i) imu.quaternion[i] = static_cast<float>(q[i]);
  for (int i = 0; i < 3; ++i) {
    imu.gyroscope[i] = static_cast<float>(physics.imu_gyro()[i]);
    imu.accelerometer[i] = static_cast<float>(physics.imu_acc()[i]);
  }
  // ZYX Euler angles from the quaternion (go2.md §2); asin's argument clamped against rounding past ±1.
  imu.rpy[0] = static_cast<float>(std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)));
  imu.rpy[1] = static_cast<float>(std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)));
  imu.rpy[2] = static_cast<float>(std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)));
  // The foot sensors (the Go2 has them; unitree_mujoco leaves them 0): the contact normal force in N, exact.
  for (std::size_t f = 0; f < 4; ++f) s.foot_force[f] = FootForceCounts(foot_force_n_[f]);
  s.reserve = last_crc_;  // simulator diagnostic: which command the state reflects (latency measurement)
  s.tick = static_cast<uint32_t>((now_ns + 500'000) / 1'000'000);  // round(t / 1 ms), wraps after 49.7 days
}

void DdsBridge::ApplySensors(const Physics& physics) noexcept {
  go2::LowStateImage& s = state_;
  World& w = *world_;
  if (w.encoders) {
    for (int i = 0; i < kLegs; ++i) {
      double q = 0, dq = 0;
      w.encoders->Measure(physics.leg_q(i), physics.leg_dq(i), &q, &dq);
      go2::MotorStateImage& m = s.motor_state[i];
      m.q = m.q_raw = static_cast<float>(q);
      m.dq = m.dq_raw = static_cast<float>(dq);
    }
  }
  if (w.imu) {
    double gyro[3], acc[3], quat[4];
    w.imu->CorruptGyro(physics.imu_gyro(), gyro);
    w.imu->CorruptAccel(physics.imu_acc(), acc);
    w.imu->CorruptQuaternion(physics.imu_quat(), quat);
    go2::IMUStateImage& imu = s.imu_state;
    for (int i = 0; i < 3; ++i) {
      imu.gyroscope[i] = static_cast<float>(gyro[i]);
      imu.accelerometer[i] = static_cast<float>(acc[i]);
    }
    for (int i = 0; i < 4; ++i) imu.quaternion[i] = static_cast<float>(quat[i]);
    Rpy(quat, imu.rpy);
  }
  if (w.foot_rng) {
    for (std::size_t f = 0; f < 4; ++f)
      s.foot_force[f] = FootForceCounts(foot_force_n_[f] + w.foot_force_noise * w.foot_rng->Gaussian());
  }
}

void DdsBridge::SendThroughLink(int64_t now_ns) noexcept {
  World& w = *world_;
  if (w.link->spec().InOutage(now_ns)) {  // the cable is cut: nothing reaches the driver
    w.link->CountCut();
    return;
  }
  int64_t release = 0;
  if (w.link->Offer(now_ns, &release) && !w.in_flight.Push(release, state_)) w.link->CountOverflow();
  while (w.in_flight.PopDue(now_ns, &w.delivered)) w.has_delivered = true;
  w.out = w.has_delivered ? w.delivered : state_;
  w.out.tick = state_.tick;  // the arrival instant (see the header: the lockstep protocol waits for it)
  writer_.Write(w.out);
}

}  // namespace locomanip::sim
