// Go2 wireless remote → TeleopCommand (config/teleop/go2_remote.yaml), the same idea as the gamepad mapping:
// left stick base velocity, right stick x yaw rate, right stick y pitch; height, arm and gripper fixed. Also
// the source logic around it: a go2.state that is not fresh, or no valid remote sample within the timeout,
// stops the base; garbage samples are counted and dropped.
#pragma once

#include <cstdint>
#include <string>

#include "config/loader/config_node.hpp"
#include "drivers/teleop/go2_remote.hpp"
#include "drivers/teleop/teleop_command.hpp"
#include "ipc/messages/robot.hpp"

namespace locomanip::teleop {

enum class Go2Stick : uint8_t { kNone, kLx, kRx, kRy, kLy };

struct StickBinding {
  Go2Stick stick = Go2Stick::kNone;
  double scale = 0.0;
};

struct Go2RemoteMapping {
  double deadband = 0.05;
  StickBinding vx{Go2Stick::kLy, 0.5}, vy{Go2Stick::kLx, -0.3}, yaw_rate{Go2Stick::kRx, -0.8},
      pitch{Go2Stick::kRy, 0.25};
  TeleopCommand fixed;         // height, arm_q, gripper
  uint16_t estop_buttons = 0;  // go2_button bits held together engage the e-stop latch (0: none)

  static Go2RemoteMapping Load(const std::string& path);  // throws config::ConfigError
  static Go2RemoteMapping Parse(const config::ConfigNode& root);

  TeleopCommand Map(const Go2RemoteSample& s) const noexcept;
};

struct Go2RemoteCounters {
  uint64_t samples = 0;  // new go2.state samples decoded
  uint64_t garbage = 0;  // of which refused (non-finite or out of range)
};

class Go2RemoteTeleop {
 public:
  Go2RemoteTeleop(const Go2RemoteMapping& m, int64_t timeout_ns) : m_(m), timeout_ns_(timeout_ns) {}

  // `fresh`: go2.state passed its freshness check this cycle; `state`: its newest sample. @realtime.
  TeleopCommand Update(bool fresh, const ipc::Go2State& state, int64_t now_ns) noexcept;

  bool active() const noexcept { return active_; }  // the last Update followed the remote (not stopped)
  const Go2RemoteCounters& counters() const noexcept { return counters_; }

 private:
  Go2RemoteMapping m_;
  int64_t timeout_ns_;
  TeleopCommand last_;
  int64_t last_good_ns_ = INT64_MIN;  // stamp of the go2.state sample `last_` came from
  uint64_t last_seq_ = 0;
  bool active_ = false;
  Go2RemoteCounters counters_;
};

}  // namespace locomanip::teleop
