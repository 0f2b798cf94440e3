// fuzz_kinova_codec: the Kinova CAN frame codec (drivers/kinova/codec.hpp).
//
// Input: the 16 bytes of a Linux `struct can_frame` (can_id little-endian in bytes 0-3, can_dlc in byte 4,
// bytes 5-7 padding, data in 8-15); a shorter input is zero-padded, extra bytes are ignored.
// Properties (beyond no crash / no sanitizer report):
//   1. Decode for Receiver::kAny succeeds exactly when it succeeds for the master or for a device, with the
//      same message; never for both.
//   2. Round trip: a decoded message encodes (Encode returns kOk), the encoded frame carries the same 11-bit
//      identifier, DLC and the same data bytes [0, DLC) as the input (the codec uses every payload bit or
//      rejects it when reserved), and decodes again to the same Message.
#include <linux/can.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/kinova/codec.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace {

using namespace locomanip::kinova;

bool Same(double a, double b) { return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b); }

// Field-by-field equality of the payload the function selects (the union's other bytes are unspecified).
bool Equal(const Message& a, const Message& b) {
  if (a.function != b.function || a.address != b.address) return false;
  switch (a.function) {
    case Function::kTorqueCommand: {
      const auto &x = a.torque_command, &y = b.torque_command;
      return Same(x.q_ref, y.q_ref) && Same(x.tau, y.tau) && x.seq == y.seq && x.mode == y.mode;
    }
    case Function::kJointFeedback: {
      const auto &x = a.joint_feedback, &y = b.joint_feedback;
      return Same(x.q, y.q) && Same(x.dq, y.dq) && Same(x.tau, y.tau) && Same(x.temperature, y.temperature) &&
             x.mode == y.mode && x.saturated == y.saturated && x.seq_echo == y.seq_echo;
    }
    case Function::kErrorReport: {
      const auto &x = a.error_report, &y = b.error_report;
      return x.code == y.code && x.mode == y.mode && x.count == y.count && Same(x.detail, y.detail);
    }
    case Function::kFingerCommand: {
      const auto &x = a.finger_command, &y = b.finger_command;
      return Same(x.q_target, y.q_target) && Same(x.max_speed, y.max_speed) && x.seq == y.seq;
    }
    case Function::kFingerFeedback: {
      const auto &x = a.finger_feedback, &y = b.finger_feedback;
      return Same(x.q, y.q) && Same(x.dq, y.dq) && Same(x.current, y.current) &&
             Same(x.temperature, y.temperature) && x.mode == y.mode && x.saturated == y.saturated &&
             x.seq_echo == y.seq_echo;
    }
    case Function::kGetFeedback:
      return true;
    case Function::kModeSwitchRequest:
      return a.mode_switch_request.mode == b.mode_switch_request.mode;
    case Function::kModeSwitchReply:
      return a.mode_switch_reply.result == b.mode_switch_reply.result;
    case Function::kClearFault:
      return a.clear_fault.code == b.clear_fault.code;
    case Function::kTorqueSafetyConfig: {
      const auto &x = a.torque_safety_config, &y = b.torque_safety_config;
      return Same(x.max_torque, y.max_torque) && Same(x.speed_fraction, y.speed_fraction);
    }
    case Function::kAck:
      return a.ack.acked == b.ack.acked && a.ack.result == b.ack.result;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  unsigned char raw[sizeof(can_frame)] = {};
  std::memcpy(raw, data, std::min(size, sizeof raw));
  can_frame frame;
  static_assert(sizeof frame == 16);
  std::memcpy(&frame, raw, sizeof frame);

  Message any, master, device;
  std::memset(&any, 0, sizeof any);
  std::memset(&master, 0, sizeof master);
  std::memset(&device, 0, sizeof device);
  const CodecStatus s_any = Decode(frame, Receiver::kAny, &any);
  const CodecStatus s_master = Decode(frame, Receiver::kMaster, &master);
  const CodecStatus s_device = Decode(frame, Receiver::kDevice, &device);
  FUZZ_CHECK(static_cast<uint8_t>(s_any) < static_cast<uint8_t>(CodecStatus::kCount), "status %u",
             static_cast<unsigned>(s_any));
  (void)ToString(s_any);

  // Property 1.
  FUZZ_CHECK(!(s_master == CodecStatus::kOk && s_device == CodecStatus::kOk),
             "frame 0x%x decodes for both the master and a device", frame.can_id);
  FUZZ_CHECK((s_any == CodecStatus::kOk) == (s_master == CodecStatus::kOk || s_device == CodecStatus::kOk),
             "kAny: %s, master: %s, device: %s", ToString(s_any), ToString(s_master), ToString(s_device));
  if (s_master == CodecStatus::kOk) FUZZ_CHECK(Equal(any, master), "kAny and kMaster decode differently");
  if (s_device == CodecStatus::kOk) FUZZ_CHECK(Equal(any, device), "kAny and kDevice decode differently");

  CodecStats stats;
  Message counted;
  DecodeCounted(frame, Receiver::kAny, &counted, &stats);
  FUZZ_CHECK(stats.decoded + stats.rejected() == 1, "stats count %llu frames",
             static_cast<unsigned long long>(stats.decoded + stats.rejected()));
  if (s_any != CodecStatus::kOk) return 0;

  // Property 2.
  can_frame again;
  const CodecStatus e = Encode(any, &again);
  FUZZ_CHECK(e == CodecStatus::kOk, "decoded frame 0x%03x (%s) does not encode: %s", frame.can_id,
             Info(any.function).name, ToString(e));
  FUZZ_CHECK(again.can_id == (frame.can_id & CAN_SFF_MASK), "can_id 0x%x re-encoded as 0x%x", frame.can_id,
             again.can_id);
  FUZZ_CHECK(again.can_dlc == frame.can_dlc, "DLC %u re-encoded as %u", frame.can_dlc, again.can_dlc);
  FUZZ_CHECK(std::memcmp(again.data, frame.data, frame.can_dlc) == 0, "%s: data bytes differ after re-encoding",
             Info(any.function).name);
  for (int i = again.can_dlc; i < CAN_MAX_DLEN; ++i)
    FUZZ_CHECK(again.data[i] == 0, "Encode left padding byte %d = 0x%02x", i, again.data[i]);
  Message back;
  std::memset(&back, 0, sizeof back);
  const CodecStatus d2 = Decode(again, Receiver::kAny, &back);
  FUZZ_CHECK(d2 == CodecStatus::kOk, "re-encoded %s does not decode: %s", Info(any.function).name, ToString(d2));
  FUZZ_CHECK(Equal(any, back), "%s: Decode(Encode(m)) != m", Info(any.function).name);
  return 0;
}
