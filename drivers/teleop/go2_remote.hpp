// Decoding the Go2 wireless remote's 40 bytes (LowState.wireless_remote, passed through as
// ipc::Go2State::wireless_remote). Layout, read from Unitree's own definition (unitreerobotics/unitree_sdk2,
// include/unitree/dds_wrapper/common/unitree_joystick.hpp @ 008157a4, struct BtnDataStruct / union
// REMOTE_DATA_RX; the older unitree_legged_sdk's xRockerBtnDataStruct is the same):
//
//   bytes 0..1    head (not interpreted)
//   bytes 2..3    16-bit button field, little-endian, bit 0 first: R1, L1, start, select, R2, L2, F1, F2,
//                 A, B, X, Y, up, right, down, left
//   bytes 4..23   five IEEE-754 float32, little-endian: lx, rx, ry, L2 (analog), ly
//   bytes 24..39  unused
//
// Sticks are in [-1, 1] (Unitree's "Remote Control Data" page, support.unitree.com/home/en/G1_developer/
// remote_control_data, same 40-byte record). Taken as x positive to the right and y positive up (away from
// the operator), which is how Unitree's examples use them; the signs live in config/teleop/go2_remote.yaml,
// so a pad that disagrees is a configuration change. Decoding assembles the words from bytes, so it does not
// depend on the host's byte order or on the alignment of the buffer.
#pragma once

#include <cstdint>

namespace locomanip::teleop {

namespace go2_button {
inline constexpr uint16_t kR1 = 1u << 0, kL1 = 1u << 1, kStart = 1u << 2, kSelect = 1u << 3;
inline constexpr uint16_t kR2 = 1u << 4, kL2 = 1u << 5, kF1 = 1u << 6, kF2 = 1u << 7;
inline constexpr uint16_t kA = 1u << 8, kB = 1u << 9, kX = 1u << 10, kY = 1u << 11;
inline constexpr uint16_t kUp = 1u << 12, kRight = 1u << 13, kDown = 1u << 14, kLeft = 1u << 15;
}  // namespace go2_button

struct Go2RemoteSample {
  uint16_t buttons = 0;  // go2_button bits
  float lx = 0, rx = 0, ry = 0, l2 = 0, ly = 0;
};

enum class Go2RemoteStatus : uint8_t {
  kOk = 0,
  kNonFinite,   // a NaN or infinite float: not a remote sample
  kOutOfRange,  // a value beyond ±(1 + kRangeTolerance): garbage or a different layout
};

inline constexpr int kGo2RemoteBytes = 40;
inline constexpr float kRangeTolerance = 0.05f;

// Decodes `bytes` into *out; *out is written only when the result is kOk. @realtime.
Go2RemoteStatus DecodeGo2Remote(const uint8_t* bytes, Go2RemoteSample* out) noexcept;

}  // namespace locomanip::teleop
