#include "drivers/teleop/script.hpp"

#include <algorithm>
#include <cmath>

namespace locomanip::teleop {

namespace {

using config::ConfigNode;

// Sanity ranges of a scripted command: wide enough for any experiment on the Go2 + Kinova, narrow enough to
// catch a typo (degrees for radians, cm for m). The arm ranges are one turn either side of zero: joints 1 and
// 4 are continuous, 2 and 3 lie in 0.82..5.46 and 0.33..5.95 rad (config/robot/go2_kinova.yaml).
constexpr double kMaxSpeed = 2.0;                       // m/s
constexpr double kMaxYawRate = 3.0;                     // rad/s
constexpr double kMinHeight = 0.10, kMaxHeight = 0.50;  // m
constexpr double kMaxPitch = 0.6;                       // rad
constexpr double kMaxArmQ = 2.0 * M_PI;

// A list of exactly n numbers, each range-checked on its own so that an error names its index.
void ReadList(const ConfigNode& node, int n, double lo, double hi, double* out) {
  if (!node.IsSequence() || node.yaml().size() != static_cast<std::size_t>(n)) {
    node.Fail("value is not a list of " + std::to_string(n) + " numbers",
              "a list of " + std::to_string(n) + " numbers");
  }
  const std::vector<ConfigNode> items = node.Items();
  for (int i = 0; i < n; ++i) out[i] = items[i].AsDouble(lo, hi);
}

double Lerp(double a, double b, double s) noexcept {
  return a + s * (b - a);
}

}  // namespace

ScriptTrajectory ScriptTrajectory::Load(const std::string& path) {
  return Parse(ConfigNode::LoadFile(path));
}

ScriptTrajectory ScriptTrajectory::Parse(const ConfigNode& root) {
  const ConfigNode list = root.Required("keyframes");
  root.CheckNoUnknownKeys();
  if (!list.IsSequence() || list.yaml().size() == 0) {
    list.Fail("value is not a non-empty list",
              "a list of keyframes {t, velocity, yaw_rate, height, pitch, arm_q, "
              "gripper}");
  }
  ScriptTrajectory s;
  TeleopCommand carried;  // the first keyframe's defaults: TeleopCommand's (= mpc::NmpcReference's)
  for (const ConfigNode& k : list.Items()) {
    if (!k.IsMap()) k.Fail("value is not a mapping", "a keyframe {t: seconds, ...}");
    Keyframe f;
    f.t = k.Required("t").AsDouble(0.0, 1e6);
    if (!s.frames_.empty()) {
      const double previous = s.frames_.back().t;
      if (f.t < previous) {
        k.Required("t").Fail("time " + std::to_string(f.t) + " s is before the previous keyframe's " +
                                 std::to_string(previous) + " s",
                             "non-decreasing keyframe times");
      }
      // Two equal times are a step; a third at the same instant could never be observed.
      if (s.frames_.size() >= 2 && f.t == previous && s.frames_[s.frames_.size() - 2].t == previous) {
        k.Required("t").Fail("a third keyframe at " + std::to_string(f.t) + " s",
                             "at most two keyframes at the same time (a step)");
      }
    }
    if (auto v = k.Optional("velocity")) ReadList(*v, 2, -kMaxSpeed, kMaxSpeed, carried.velocity);
    carried.yaw_rate = k.GetDouble("yaw_rate", carried.yaw_rate, -kMaxYawRate, kMaxYawRate);
    carried.height = k.GetDouble("height", carried.height, kMinHeight, kMaxHeight);
    carried.pitch = k.GetDouble("pitch", carried.pitch, -kMaxPitch, kMaxPitch);
    if (auto q = k.Optional("arm_q")) ReadList(*q, 4, -kMaxArmQ, kMaxArmQ, carried.arm_q);
    carried.gripper = k.GetDouble("gripper", carried.gripper, 0.0, 1.0);
    k.CheckNoUnknownKeys();
    f.command = carried;
    s.frames_.push_back(f);
  }
  return s;
}

TeleopCommand ScriptTrajectory::Sample(double t) const noexcept {
  if (!(t > frames_.front().t)) return frames_.front().command;  // also NaN: hold the start
  if (t >= frames_.back().t) return frames_.back().command;
  // First keyframe strictly after t; the one before it is the last at or before t (so a step applies at its
  // time).
  const auto next = std::upper_bound(frames_.begin(), frames_.end(), t,
                                     [](double time, const Keyframe& k) { return time < k.t; });
  const Keyframe& b = *next;
  const Keyframe& a = *(next - 1);
  const double s = (t - a.t) / (b.t - a.t);  // b.t > t >= a.t, so b.t > a.t
  TeleopCommand c;
  for (int i = 0; i < 2; ++i) c.velocity[i] = Lerp(a.command.velocity[i], b.command.velocity[i], s);
  c.yaw_rate = Lerp(a.command.yaw_rate, b.command.yaw_rate, s);
  c.height = Lerp(a.command.height, b.command.height, s);
  c.pitch = Lerp(a.command.pitch, b.command.pitch, s);
  for (int j = 0; j < 4; ++j) c.arm_q[j] = Lerp(a.command.arm_q[j], b.command.arm_q[j], s);
  c.gripper = Lerp(a.command.gripper, b.command.gripper, s);
  return c;
}

}  // namespace locomanip::teleop
