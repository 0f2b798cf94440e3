#include "drivers/teleop/go2_remote_mapping.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "drivers/teleop/deadband.hpp"

namespace locomanip::teleop {

namespace {

using config::ConfigNode;

void ReadStick(const ConfigNode& axes, const char* key, double max_scale, StickBinding* b) {
  auto n = axes.Optional(key);
  if (!n) return;
  const std::string s = n->Required("stick").AsEnum({"none", "lx", "rx", "ry", "ly"});
  b->stick = s == "lx"   ? Go2Stick::kLx
             : s == "rx" ? Go2Stick::kRx
             : s == "ry" ? Go2Stick::kRy
             : s == "ly" ? Go2Stick::kLy
                         : Go2Stick::kNone;
  b->scale = n->Required("scale").AsDouble(-max_scale, max_scale);
  n->CheckNoUnknownKeys();
}

double Stick(const Go2RemoteSample& s, const StickBinding& b, double deadband) noexcept {
  double x = 0.0;
  switch (b.stick) {
    case Go2Stick::kLx:
      x = s.lx;
      break;
    case Go2Stick::kRx:
      x = s.rx;
      break;
    case Go2Stick::kRy:
      x = s.ry;
      break;
    case Go2Stick::kLy:
      x = s.ly;
      break;
    case Go2Stick::kNone:
      return 0.0;
  }
  return b.scale * Deadband(x, deadband);
}

}  // namespace

Go2RemoteMapping Go2RemoteMapping::Load(const std::string& path) {
  return Parse(ConfigNode::LoadFile(path));
}

Go2RemoteMapping Go2RemoteMapping::Parse(const ConfigNode& root) {
  Go2RemoteMapping m;
  m.deadband = root.GetDouble("deadband", m.deadband, 0.0, 0.9);
  if (auto axes = root.Optional("axes")) {
    ReadStick(*axes, "vx", 2.0, &m.vx);
    ReadStick(*axes, "vy", 2.0, &m.vy);
    ReadStick(*axes, "yaw_rate", 3.0, &m.yaw_rate);
    ReadStick(*axes, "pitch", 0.6, &m.pitch);
    axes->CheckNoUnknownKeys();
  }
  m.fixed.height = root.GetDouble("height", m.fixed.height, 0.10, 0.50);
  if (auto q = root.Optional("arm_q")) {
    if (!q->IsSequence() || q->yaml().size() != 4)
      q->Fail("value is not a list of 4 numbers", "4 angles in rad");
    const std::vector<ConfigNode> items = q->Items();
    for (int j = 0; j < 4; ++j) m.fixed.arm_q[j] = items[j].AsDouble(-2.0 * M_PI, 2.0 * M_PI);
  }
  m.fixed.gripper = root.GetDouble("gripper", m.fixed.gripper, 0.0, 1.0);
  if (auto e = root.Optional("estop")) {  // e.g. [L2, B]: every one held at once
    static const char* kNames[16] = {"R1", "L1", "start", "select", "R2", "L2",    "F1",   "F2",
                                     "A",  "B",  "X",     "Y",      "up", "right", "down", "left"};
    if (!e->IsSequence()) e->Fail("value is not a list of button names", "e.g. [L2, B]");
    const std::vector<std::string> allowed(kNames, kNames + 16);
    for (const ConfigNode& item : e->Items()) {
      const std::string name = item.AsEnum(allowed);
      for (int b = 0; b < 16; ++b)
        if (name == kNames[b]) m.estop_buttons = static_cast<uint16_t>(m.estop_buttons | (1u << b));
    }
  }
  root.CheckNoUnknownKeys();
  return m;
}

TeleopCommand Go2RemoteMapping::Map(const Go2RemoteSample& s) const noexcept {
  TeleopCommand c = fixed;
  c.velocity[0] = Stick(s, vx, deadband);
  c.velocity[1] = Stick(s, vy, deadband);
  c.yaw_rate = Stick(s, yaw_rate, deadband);
  c.pitch = Stick(s, pitch, deadband);
  c.estop = estop_buttons != 0 && (s.buttons & estop_buttons) == estop_buttons;
  return c;
}

TeleopCommand Go2RemoteTeleop::Update(bool fresh, const ipc::Go2State& state, int64_t now_ns) noexcept {
  if (fresh && state.header.seq != last_seq_) {
    last_seq_ = state.header.seq;
    ++counters_.samples;
    Go2RemoteSample s;
    if (DecodeGo2Remote(state.wireless_remote, &s) == Go2RemoteStatus::kOk) {
      last_ = m_.Map(s);
      last_good_ns_ = state.header.stamp_ns;
    } else {
      ++counters_.garbage;  // dropped: the previous good sample stands until it times out
    }
  }
  // A stale go2.state, or garbage for longer than the timeout, stops the base: the remote's last word must
  // not keep the robot walking.
  active_ = fresh && last_good_ns_ != INT64_MIN && now_ns - last_good_ns_ <= timeout_ns_;
  if (active_) return last_;
  TeleopCommand c = m_.fixed;
  StopBase(&c);
  return c;
}

}  // namespace locomanip::teleop
