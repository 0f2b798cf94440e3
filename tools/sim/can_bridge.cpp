#include "tools/sim/can_bridge.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "tools/sim/world/delay_line.hpp"
#include "tools/sim/world/encoder_noise.hpp"

namespace locomanip::sim {

struct CanBridge::World {
  std::optional<world::EncoderNoise> encoders;
  int64_t command_delay_ns = 0;
  std::optional<world::LinkModel> link;
  world::DelayLine<can_frame, 1024> commands;  // master → actuators, with the command delay
  world::DelayLine<can_frame, 1024> replies;   // actuators → master, through the feedback link
};

CanBridge::CanBridge(const CanBridgeConfig& config)
    : transport_(kinova::DatagramCanTransport::Open(
          kinova::DatagramCanConfig::ForLink(config.link, kinova::LinkEnd::kDevice, config.dir))),
      emulator_(config.emulator) {}
CanBridge::~CanBridge() = default;

void CanBridge::EnableWorld(const config::EncoderSpec& encoders, const config::LinkSpec& link,
                            double command_delay_ms, uint64_t seed) {
  world_ = std::make_unique<World>();
  if (encoders.enabled()) world_->encoders.emplace(encoders, seed, world::Salt::kArmEncoders);
  world_->command_delay_ns = std::llround(command_delay_ms * 1e6);
  if (link.enabled()) world_->link.emplace(link, seed, world::Salt::kArmLink);
}

const world::LinkCounters* CanBridge::link_counters() const noexcept {
  return world_ && world_->link ? &world_->link->counters() : nullptr;
}

void CanBridge::Measure(Physics* physics) noexcept {
  // The measured state the actuators report (and hold from): joint position, velocity, the torque applied during
  // the last step; 25 °C. Fingers report their servo force in the current field (the finger "current" is the
  // linear actuator's; the simulated finger is a position servo).
  for (int j = 0; j < kArm; ++j) {
    double q = physics->arm_q(j), dq = physics->arm_dq(j);
    if (world_ && world_->encoders) world_->encoders->Measure(physics->arm_q(j), physics->arm_dq(j), &q, &dq);
    emulator_.SetMeasured(j, q, dq, physics->arm_tau(j), 25.0);
  }
  for (int f = 0; f < kFingerCount; ++f)
    emulator_.SetFingerMeasured(f, physics->finger_q(f), physics->finger_dq(f), physics->finger_force(f), 25.0);
}

void CanBridge::Receive(int64_t now_ns) noexcept {
  // A master's frames arrive synchronously (AF_UNIX datagrams are queued when its send returns), so everything
  // sent during this instant's cycles is already here.
  rx_.Clear();
  can_frame frame;
  const bool delayed = world_ && world_->command_delay_ns > 0;
  // A cut arm link (the world's arm_link.outage_s) loses the master's frames too.
  const bool cut = world_ && world_->link && world_->link->spec().InOutage(now_ns);
  while (transport_.Receive(&frame, std::chrono::nanoseconds(0)) == kinova::TransportStatus::kOk) {
    ++counters_.frames_received;
    if (cut) {
      world_->link->CountCut();
      continue;
    }
    if (delayed) {
      if (!world_->commands.Push(now_ns + world_->command_delay_ns, frame)) ++counters_.rx_overflow;
      continue;
    }
    if (!rx_.Push(frame)) {
      ++counters_.rx_overflow;  // a batch holds a full master step (32 frames); more is a misbehaving master
      break;
    }
  }
  if (!delayed) return;
  // Due frames in arrival order; what does not fit in this step's batch stays queued for the next step.
  can_frame due;
  while (rx_.count < kinova::FrameBatch::kCapacity && world_->commands.PopDue(now_ns, &due)) rx_.Push(due);
}

void CanBridge::Send(const can_frame& f) noexcept {
  if (transport_.Send(f) == kinova::TransportStatus::kOk)
    ++counters_.frames_sent;
  else
    ++counters_.send_failures;
}

void CanBridge::SendReplies(int64_t now_ns) noexcept {
  if (!(world_ && world_->link)) {
    for (const can_frame& f : tx_.view()) Send(f);
    return;
  }
  world::LinkModel& link = *world_->link;
  if (link.spec().InOutage(now_ns)) {  // the link is cut: no feedback reaches the master
    for (std::size_t i = 0; i < tx_.view().size(); ++i) link.CountCut();
    return;
  }
  for (const can_frame& f : tx_.view()) {
    int64_t release = 0;
    if (link.Offer(now_ns, &release) && !world_->replies.Push(release, f)) link.CountOverflow();
  }
  can_frame due;
  while (world_->replies.PopDue(now_ns, &due)) Send(due);
}

void CanBridge::Step(int64_t now_ns, Physics* physics) noexcept {
  Measure(physics);
  Receive(now_ns);
  emulator_.Step(now_ns, rx_.view(), &tx_);
  SendReplies(now_ns);
  for (int j = 0; j < kArm; ++j) physics->SetArmTorque(j, emulator_.AppliedTorque(j));
  for (int f = 0; f < kFingerCount; ++f) physics->SetFingerTarget(f, emulator_.FingerTarget(f));
}

}  // namespace locomanip::sim
