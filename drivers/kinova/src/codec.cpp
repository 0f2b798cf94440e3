// Frame codec implementation. Every payload is read and written as one little-endian 64-bit word; a field is
// a (least significant bit, width) pair in that word, which is the DBC "Intel" layout. PROTOCOL.md has the
// tables.
#include "drivers/kinova/codec.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace locomanip::kinova {
namespace {

// ---- 64-bit little-endian payload word ----
uint64_t LoadWord(const uint8_t* data, int dlc) noexcept {
  uint64_t w = 0;
  for (int i = 0; i < dlc; ++i) w |= static_cast<uint64_t>(data[i]) << (8 * i);
  return w;
}
void StoreWord(uint64_t w, uint8_t* data) noexcept {
  for (int i = 0; i < CAN_MAX_DLEN; ++i) data[i] = static_cast<uint8_t>(w >> (8 * i));
}
constexpr uint64_t Mask(int width) {
  return width >= 64 ? ~0ull : (1ull << width) - 1;
}
void Put(uint64_t* w, int lsb, int width, uint64_t raw) noexcept {
  *w |= (raw & Mask(width)) << lsb;
}
uint64_t GetU(uint64_t w, int lsb, int width) noexcept {
  return (w >> lsb) & Mask(width);
}
int64_t GetS(uint64_t w, int lsb, int width) noexcept {
  const uint64_t u = GetU(w, lsb, width);
  const uint64_t sign = 1ull << (width - 1);
  return static_cast<int64_t>((u ^ sign) - sign);  // sign extension
}
void PutS(uint64_t* w, int lsb, int width, int64_t raw) noexcept {
  Put(w, lsb, width, static_cast<uint64_t>(raw));
}

// ---- Scaling ----
constexpr int64_t MaxSigned(int width) {
  return (int64_t{1} << (width - 1)) - 1;
}
constexpr int64_t MinSigned(int width) {
  return -(int64_t{1} << (width - 1));
}

// Command value: must be finite and representable, else the status says why.
CodecStatus ScaleStrict(double value, double lsb, int64_t lo, int64_t hi, int64_t* raw) noexcept {
  if (!std::isfinite(value)) return CodecStatus::kNotFinite;
  const double r = std::nearbyint(value / lsb);
  if (!(r >= static_cast<double>(lo) && r <= static_cast<double>(hi))) return CodecStatus::kOutOfRange;
  *raw = static_cast<int64_t>(r);
  return CodecStatus::kOk;
}
// Measured value: must be finite; clipped to the wire range, and *saturated set when clipped.
CodecStatus ScaleClip(double value, double lsb, double offset, int64_t lo, int64_t hi, int64_t* raw,
                      bool* saturated) noexcept {
  if (!std::isfinite(value)) return CodecStatus::kNotFinite;
  double r = std::nearbyint((value - offset) / lsb);
  if (r < static_cast<double>(lo)) {
    r = static_cast<double>(lo);
    *saturated = true;
  } else if (r > static_cast<double>(hi)) {
    r = static_cast<double>(hi);
    *saturated = true;
  }
  *raw = static_cast<int64_t>(r);
  return CodecStatus::kOk;
}

uint32_t FloatBits(double v) noexcept {
  return std::bit_cast<uint32_t>(static_cast<float>(v));
}
double BitsFloat(uint64_t bits) noexcept {
  return std::bit_cast<float>(static_cast<uint32_t>(bits));
}

#define LOCOMANIP_KINOVA_TRY(expr)                   \
  do {                                               \
    const CodecStatus status_ = (expr);              \
    if (status_ != CodecStatus::kOk) return status_; \
  } while (false)

// ---- Field layouts (bit offsets in the payload word); see PROTOCOL.md ----
// Torque command, DLC 8.
constexpr int kTcQ = 0, kTcQW = 24, kTcTau = 24, kTcTauW = 16, kTcSeq = 40, kTcMode = 48, kTcReserved = 56;
// Joint feedback, DLC 8, bit-packed.
constexpr int kFbQ = 0, kFbQW = 24, kFbDq = 24, kFbDqW = 14, kFbTau = 38, kFbTauW = 14, kFbTemp = 52,
              kFbTempW = 7, kFbMode = 59, kFbSat = 61, kFbSeq = 62;
// Finger feedback status byte (byte 7).
constexpr int kFfStatus = 56, kFfMode = 0, kFfSat = 2, kFfSeq = 3, kFfReserved = 5;

bool IsDeviceFunction(uint8_t code) noexcept {
  const FunctionInfo info = Info(static_cast<Function>(code));
  return info.known && info.direction == Direction::kToDevice;
}

CodecStatus EncodePayload(const Message& m, uint64_t* w) noexcept {
  switch (m.function) {
    case Function::kTorqueCommand: {
      const TorqueCommand& c = m.torque_command;
      int64_t q = 0, tau = 0;
      LOCOMANIP_KINOVA_TRY(ScaleStrict(c.q_ref, kPositionLsb, MinSigned(kTcQW), MaxSigned(kTcQW), &q));
      LOCOMANIP_KINOVA_TRY(
          ScaleStrict(c.tau, kCommandTorqueLsb, MinSigned(kTcTauW), MaxSigned(kTcTauW), &tau));
      if (c.mode != CommandMode::kHold && c.mode != CommandMode::kTorque) return CodecStatus::kBadField;
      PutS(w, kTcQ, kTcQW, q);
      PutS(w, kTcTau, kTcTauW, tau);
      Put(w, kTcSeq, 8, c.seq);
      Put(w, kTcMode, 8, static_cast<uint8_t>(c.mode));
      return CodecStatus::kOk;
    }
    case Function::kJointFeedback: {
      const JointFeedback& f = m.joint_feedback;
      bool sat = f.saturated;
      int64_t q = 0, dq = 0, tau = 0, temp = 0;
      LOCOMANIP_KINOVA_TRY(ScaleClip(f.q, kPositionLsb, 0.0, MinSigned(kFbQW), MaxSigned(kFbQW), &q, &sat));
      LOCOMANIP_KINOVA_TRY(
          ScaleClip(f.dq, kFeedbackVelocityLsb, 0.0, MinSigned(kFbDqW), MaxSigned(kFbDqW), &dq, &sat));
      LOCOMANIP_KINOVA_TRY(
          ScaleClip(f.tau, kFeedbackTorqueLsb, 0.0, MinSigned(kFbTauW), MaxSigned(kFbTauW), &tau, &sat));
      LOCOMANIP_KINOVA_TRY(ScaleClip(f.temperature, 1.0, kTemperatureOffset, 0,
                                     static_cast<int64_t>(Mask(kFbTempW)), &temp, &sat));
      if (static_cast<uint8_t>(f.mode) > 3) return CodecStatus::kBadField;
      PutS(w, kFbQ, kFbQW, q);
      PutS(w, kFbDq, kFbDqW, dq);
      PutS(w, kFbTau, kFbTauW, tau);
      Put(w, kFbTemp, kFbTempW, static_cast<uint64_t>(temp));
      Put(w, kFbMode, 2, static_cast<uint8_t>(f.mode));
      Put(w, kFbSat, 1, sat ? 1 : 0);
      Put(w, kFbSeq, 2, f.seq_echo);
      return CodecStatus::kOk;
    }
    case Function::kErrorReport: {
      const ErrorReport& e = m.error_report;
      if (static_cast<uint8_t>(e.code) > kMaxErrorCode || e.mode > 3) return CodecStatus::kBadField;
      if (!std::isfinite(e.detail)) return CodecStatus::kNotFinite;
      if (!std::isfinite(static_cast<float>(e.detail))) return CodecStatus::kOutOfRange;
      Put(w, 0, 8, static_cast<uint8_t>(e.code));
      Put(w, 8, 8, e.mode);
      Put(w, 16, 16, e.count);
      Put(w, 32, 32, FloatBits(e.detail));
      return CodecStatus::kOk;
    }
    case Function::kFingerCommand: {
      const FingerCommand& c = m.finger_command;
      int64_t q = 0, v = 0;
      if (!std::isfinite(c.q_target) || !std::isfinite(c.max_speed)) return CodecStatus::kNotFinite;
      if (c.q_target < kFingerOpenRad || c.q_target > kFingerClosedRad) return CodecStatus::kOutOfRange;
      LOCOMANIP_KINOVA_TRY(ScaleStrict(c.q_target, kFingerPositionLsb, 0, MaxSigned(16), &q));
      LOCOMANIP_KINOVA_TRY(ScaleStrict(c.max_speed, kFingerMaxSpeedLsb, 0, 0xFFFF, &v));
      PutS(w, 0, 16, q);
      Put(w, 16, 16, static_cast<uint64_t>(v));
      Put(w, 32, 8, c.seq);
      return CodecStatus::kOk;
    }
    case Function::kFingerFeedback: {
      const FingerFeedback& f = m.finger_feedback;
      bool sat = f.saturated;
      int64_t q = 0, dq = 0, cur = 0, temp = 0;
      LOCOMANIP_KINOVA_TRY(ScaleClip(f.q, kFingerPositionLsb, 0.0, MinSigned(16), MaxSigned(16), &q, &sat));
      LOCOMANIP_KINOVA_TRY(ScaleClip(f.dq, kFingerVelocityLsb, 0.0, MinSigned(16), MaxSigned(16), &dq, &sat));
      LOCOMANIP_KINOVA_TRY(
          ScaleClip(f.current, kFingerCurrentLsb, 0.0, MinSigned(16), MaxSigned(16), &cur, &sat));
      LOCOMANIP_KINOVA_TRY(ScaleClip(f.temperature, 1.0, 0.0, MinSigned(8), MaxSigned(8), &temp, &sat));
      if (f.mode != JointMode::kPosition && f.mode != JointMode::kFault) return CodecStatus::kBadField;
      PutS(w, 0, 16, q);
      PutS(w, 16, 16, dq);
      PutS(w, 32, 16, cur);
      PutS(w, 48, 8, temp);
      Put(w, kFfStatus + kFfMode, 2, static_cast<uint8_t>(f.mode));
      Put(w, kFfStatus + kFfSat, 1, sat ? 1 : 0);
      Put(w, kFfStatus + kFfSeq, 2, f.seq_echo);
      return CodecStatus::kOk;
    }
    case Function::kGetFeedback:
      return CodecStatus::kOk;
    case Function::kModeSwitchRequest: {
      const auto v = static_cast<uint16_t>(m.mode_switch_request.mode);
      if (v != 0x0000 && v != 0x0001) return CodecStatus::kBadField;
      Put(w, 0, 16, v);
      return CodecStatus::kOk;
    }
    case Function::kModeSwitchReply: {
      const auto v = static_cast<uint16_t>(m.mode_switch_reply.result);
      if (v != 0x0000 && v != 0x0001 && v != 0x0101) return CodecStatus::kBadField;
      Put(w, 0, 16, v);
      return CodecStatus::kOk;
    }
    case Function::kClearFault: {
      if (static_cast<uint8_t>(m.clear_fault.code) > kMaxErrorCode) return CodecStatus::kBadField;
      Put(w, 0, 8, static_cast<uint8_t>(m.clear_fault.code));
      return CodecStatus::kOk;
    }
    case Function::kTorqueSafetyConfig: {
      const TorqueSafetyConfig& c = m.torque_safety_config;
      if (!std::isfinite(c.max_torque) || !std::isfinite(c.speed_fraction)) return CodecStatus::kNotFinite;
      if (!(c.max_torque > 0.0 && c.max_torque <= kSafetyMaxTorqueCeiling)) return CodecStatus::kOutOfRange;
      if (!(c.speed_fraction > 0.0 && c.speed_fraction <= 1.0)) return CodecStatus::kOutOfRange;
      Put(w, 0, 32, FloatBits(c.max_torque));
      Put(w, 32, 32, FloatBits(c.speed_fraction));
      return CodecStatus::kOk;
    }
    case Function::kAck: {
      const uint8_t acked = static_cast<uint8_t>(m.ack.acked);
      const uint8_t result = static_cast<uint8_t>(m.ack.result);
      if (!IsDeviceFunction(acked) || result > 1) return CodecStatus::kBadField;
      Put(w, 0, 8, acked);
      Put(w, 8, 8, result);
      return CodecStatus::kOk;
    }
  }
  return CodecStatus::kUnknownFunction;
}

CodecStatus DecodePayload(uint64_t w, Message* m) noexcept {
  switch (m->function) {
    case Function::kTorqueCommand: {
      if (GetU(w, kTcReserved, 8) != 0) return CodecStatus::kReservedNonZero;
      const uint64_t mode = GetU(w, kTcMode, 8);
      if (mode > 1) return CodecStatus::kBadField;
      TorqueCommand& c = m->torque_command;
      c.q_ref = static_cast<double>(GetS(w, kTcQ, kTcQW)) * kPositionLsb;
      c.tau = static_cast<double>(GetS(w, kTcTau, kTcTauW)) * kCommandTorqueLsb;
      c.seq = static_cast<uint8_t>(GetU(w, kTcSeq, 8));
      c.mode = static_cast<CommandMode>(mode);
      return CodecStatus::kOk;
    }
    case Function::kJointFeedback: {
      // Every bit is a field and every value is valid: only id and DLC can be wrong.
      JointFeedback& f = m->joint_feedback;
      f.q = static_cast<double>(GetS(w, kFbQ, kFbQW)) * kPositionLsb;
      f.dq = static_cast<double>(GetS(w, kFbDq, kFbDqW)) * kFeedbackVelocityLsb;
      f.tau = static_cast<double>(GetS(w, kFbTau, kFbTauW)) * kFeedbackTorqueLsb;
      f.temperature = static_cast<double>(GetU(w, kFbTemp, kFbTempW)) + kTemperatureOffset;
      f.mode = static_cast<JointMode>(GetU(w, kFbMode, 2));
      f.saturated = GetU(w, kFbSat, 1) != 0;
      f.seq_echo = static_cast<uint8_t>(GetU(w, kFbSeq, 2));
      return CodecStatus::kOk;
    }
    case Function::kErrorReport: {
      ErrorReport& e = m->error_report;
      const uint64_t code = GetU(w, 0, 8), mode = GetU(w, 8, 8);
      if (code > kMaxErrorCode || mode > 3) return CodecStatus::kBadField;
      e.code = static_cast<ErrorCode>(code);
      e.mode = static_cast<uint8_t>(mode);
      e.count = static_cast<uint16_t>(GetU(w, 16, 16));
      e.detail = BitsFloat(GetU(w, 32, 32));
      if (!std::isfinite(e.detail)) return CodecStatus::kNotFinite;
      return CodecStatus::kOk;
    }
    case Function::kFingerCommand: {
      if (GetU(w, 40, 8) != 0) return CodecStatus::kReservedNonZero;
      const int64_t q = GetS(w, 0, 16);
      constexpr int64_t kClosedRaw = static_cast<int64_t>(kFingerClosedRad / kFingerPositionLsb + 0.5);
      if (q < 0 || q > kClosedRaw) return CodecStatus::kOutOfRange;
      FingerCommand& c = m->finger_command;
      c.q_target = static_cast<double>(q) * kFingerPositionLsb;
      c.max_speed = static_cast<double>(GetU(w, 16, 16)) * kFingerMaxSpeedLsb;
      c.seq = static_cast<uint8_t>(GetU(w, 32, 8));
      return CodecStatus::kOk;
    }
    case Function::kFingerFeedback: {
      if (GetU(w, kFfStatus + kFfReserved, 3) != 0) return CodecStatus::kReservedNonZero;
      const uint64_t mode = GetU(w, kFfStatus + kFfMode, 2);
      if (mode != static_cast<uint8_t>(JointMode::kPosition) &&
          mode != static_cast<uint8_t>(JointMode::kFault))
        return CodecStatus::kBadField;
      FingerFeedback& f = m->finger_feedback;
      f.q = static_cast<double>(GetS(w, 0, 16)) * kFingerPositionLsb;
      f.dq = static_cast<double>(GetS(w, 16, 16)) * kFingerVelocityLsb;
      f.current = static_cast<double>(GetS(w, 32, 16)) * kFingerCurrentLsb;
      f.temperature = static_cast<double>(GetS(w, 48, 8));
      f.mode = static_cast<JointMode>(mode);
      f.saturated = GetU(w, kFfStatus + kFfSat, 1) != 0;
      f.seq_echo = static_cast<uint8_t>(GetU(w, kFfStatus + kFfSeq, 2));
      return CodecStatus::kOk;
    }
    case Function::kGetFeedback:
      return CodecStatus::kOk;
    case Function::kModeSwitchRequest: {
      const uint64_t v = GetU(w, 0, 16);
      if (v != 0x0000 && v != 0x0001) return CodecStatus::kBadField;
      m->mode_switch_request.mode = static_cast<RequestedMode>(v);
      return CodecStatus::kOk;
    }
    case Function::kModeSwitchReply: {
      const uint64_t v = GetU(w, 0, 16);
      if (v != 0x0000 && v != 0x0001 && v != 0x0101) return CodecStatus::kBadField;
      m->mode_switch_reply.result = static_cast<ModeSwitchResult>(v);
      return CodecStatus::kOk;
    }
    case Function::kClearFault: {
      const uint64_t code = GetU(w, 0, 8);
      if (code > kMaxErrorCode) return CodecStatus::kBadField;
      m->clear_fault.code = static_cast<ErrorCode>(code);
      return CodecStatus::kOk;
    }
    case Function::kTorqueSafetyConfig: {
      TorqueSafetyConfig& c = m->torque_safety_config;
      c.max_torque = BitsFloat(GetU(w, 0, 32));
      c.speed_fraction = BitsFloat(GetU(w, 32, 32));
      if (!std::isfinite(c.max_torque) || !std::isfinite(c.speed_fraction)) return CodecStatus::kNotFinite;
      if (!(c.max_torque > 0.0 && c.max_torque <= kSafetyMaxTorqueCeiling)) return CodecStatus::kOutOfRange;
      if (!(c.speed_fraction > 0.0 && c.speed_fraction <= 1.0)) return CodecStatus::kOutOfRange;
      return CodecStatus::kOk;
    }
    case Function::kAck: {
      const uint64_t acked = GetU(w, 0, 8), result = GetU(w, 8, 8);
      if (!IsDeviceFunction(static_cast<uint8_t>(acked)) || result > 1) return CodecStatus::kBadField;
      m->ack.acked = static_cast<Function>(acked);
      m->ack.result = static_cast<AckResult>(result);
      return CodecStatus::kOk;
    }
  }
  return CodecStatus::kUnknownFunction;
}

#undef LOCOMANIP_KINOVA_TRY

}  // namespace

const char* ToString(CodecStatus status) noexcept {
  switch (status) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kFrameFormat:
      return "frame_format";
    case CodecStatus::kErrorFrame:
      return "error_frame";
    case CodecStatus::kUnknownFunction:
      return "unknown_function";
    case CodecStatus::kBadAddress:
      return "bad_address";
    case CodecStatus::kWrongDirection:
      return "wrong_direction";
    case CodecStatus::kWrongDlc:
      return "wrong_dlc";
    case CodecStatus::kReservedNonZero:
      return "reserved_nonzero";
    case CodecStatus::kBadField:
      return "bad_field";
    case CodecStatus::kNotFinite:
      return "not_finite";
    case CodecStatus::kOutOfRange:
      return "out_of_range";
    case CodecStatus::kCount:
      break;
  }
  return "invalid";
}

CodecStatus Encode(const Message& message, can_frame* frame) noexcept {
  const FunctionInfo info = Info(message.function);
  if (!info.known) return CodecStatus::kUnknownFunction;
  if (!AddressAllowed(info.addresses, message.address)) return CodecStatus::kBadAddress;
  uint64_t w = 0;
  const CodecStatus status = EncodePayload(message, &w);
  if (status != CodecStatus::kOk) return status;
  std::memset(frame, 0, sizeof(*frame));
  frame->can_id = CanId(message.function, message.address);
  // can_dlc (not the newer alias `len`) so the code also builds against pre-5.11 kernel headers on the robot.
  frame->can_dlc = info.dlc;
  StoreWord(w, frame->data);
  return CodecStatus::kOk;
}

CodecStatus Decode(const can_frame& frame, Receiver receiver, Message* message) noexcept {
  if (frame.can_id & CAN_ERR_FLAG) return CodecStatus::kErrorFrame;
  if (frame.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) return CodecStatus::kFrameFormat;
  // A standard frame's identifier is 11 bits: anything above them is a malformed frame, not one of ours.
  if (frame.can_id & CAN_EFF_MASK & ~CAN_SFF_MASK) return CodecStatus::kFrameFormat;
  const uint32_t id = frame.can_id & CAN_SFF_MASK;
  const auto function = static_cast<Function>(id >> kFunctionShift);
  const auto address = static_cast<uint8_t>(id & kAddressMask);
  const FunctionInfo info = Info(function);
  if (!info.known) return CodecStatus::kUnknownFunction;
  if (!AddressAllowed(info.addresses, address)) return CodecStatus::kBadAddress;
  if ((receiver == Receiver::kMaster && info.direction != Direction::kToMaster) ||
      (receiver == Receiver::kDevice && info.direction != Direction::kToDevice))
    return CodecStatus::kWrongDirection;
  if (frame.can_dlc != info.dlc) return CodecStatus::kWrongDlc;
  message->function = function;
  message->address = address;
  return DecodePayload(LoadWord(frame.data, info.dlc), message);
}

namespace {
template <class Payload>
CodecStatus EncodeWith(Function f, uint8_t address, Payload Message::*member, const Payload& p,
                       can_frame* frame) noexcept {
  Message m{};
  m.function = f;
  m.address = address;
  m.*member = p;
  return Encode(m, frame);
}
}  // namespace

CodecStatus EncodeTorqueCommand(uint8_t address, const TorqueCommand& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kTorqueCommand, address, &Message::torque_command, m, frame);
}
CodecStatus EncodeJointFeedback(uint8_t address, const JointFeedback& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kJointFeedback, address, &Message::joint_feedback, m, frame);
}
CodecStatus EncodeErrorReport(uint8_t address, const ErrorReport& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kErrorReport, address, &Message::error_report, m, frame);
}
CodecStatus EncodeFingerCommand(uint8_t address, const FingerCommand& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kFingerCommand, address, &Message::finger_command, m, frame);
}
CodecStatus EncodeFingerFeedback(uint8_t address, const FingerFeedback& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kFingerFeedback, address, &Message::finger_feedback, m, frame);
}
CodecStatus EncodeGetFeedback(uint8_t address, can_frame* frame) noexcept {
  return EncodeWith(Function::kGetFeedback, address, &Message::get_feedback, GetFeedback{}, frame);
}
CodecStatus EncodeModeSwitchRequest(uint8_t address, const ModeSwitchRequest& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kModeSwitchRequest, address, &Message::mode_switch_request, m, frame);
}
CodecStatus EncodeModeSwitchReply(uint8_t address, const ModeSwitchReply& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kModeSwitchReply, address, &Message::mode_switch_reply, m, frame);
}
CodecStatus EncodeClearFault(uint8_t address, const ClearFault& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kClearFault, address, &Message::clear_fault, m, frame);
}
CodecStatus EncodeTorqueSafetyConfig(uint8_t address, const TorqueSafetyConfig& m,
                                     can_frame* frame) noexcept {
  return EncodeWith(Function::kTorqueSafetyConfig, address, &Message::torque_safety_config, m, frame);
}
CodecStatus EncodeAck(uint8_t address, const Ack& m, can_frame* frame) noexcept {
  return EncodeWith(Function::kAck, address, &Message::ack, m, frame);
}

}  // namespace locomanip::kinova
