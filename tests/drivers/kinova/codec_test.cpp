// Claims about the frame codec: every message survives encode → decode within its wire resolution, the
// identifier layout gives torque commands and feedback the highest priority, bad frames are rejected and
// counted per kind, and encode/decode never allocate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "alloc_guard.hpp"
#include "drivers/kinova/codec.hpp"

namespace locomanip::kinova {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Message RoundTrip(const Message& in, Receiver receiver) {
  can_frame frame;
  EXPECT_EQ(Encode(in, &frame), CodecStatus::kOk);
  Message out;
  EXPECT_EQ(Decode(frame, receiver, &out), CodecStatus::kOk);
  EXPECT_EQ(out.function, in.function);
  EXPECT_EQ(out.address, in.address);
  return out;
}

Message Make(Function f, uint8_t address) {
  Message m{};
  m.function = f;
  m.address = address;
  return m;
}

TEST(KinovaCodec, IdentifierLayoutPutsTorqueCommandsAndFeedbackAheadOfEverythingElse) {
  // Lower identifier wins arbitration: every torque command and feedback id is below every other id.
  uint32_t max_hot = 0, min_other = 0x7FF;
  for (unsigned code = 0; code < 64; ++code) {
    const auto f = static_cast<Function>(code);
    if (!Info(f).known) continue;
    for (unsigned a = 0; a < 32; ++a) {
      if (!AddressAllowed(Info(f).addresses, static_cast<uint8_t>(a))) continue;
      const uint32_t id = CanId(f, static_cast<uint8_t>(a));
      EXPECT_LE(id, CAN_SFF_MASK);
      if (f == Function::kTorqueCommand || f == Function::kJointFeedback)
        max_hot = std::max(max_hot, id);
      else
        min_other = std::min(min_other, id);
    }
  }
  EXPECT_LT(max_hot, min_other);
  EXPECT_EQ(CanId(Function::kTorqueCommand, 0x10), 0x030u);
  EXPECT_EQ(CanId(Function::kJointFeedback, 0x13), 0x053u);
}

TEST(KinovaCodec, TorqueCommandRoundTripsWithinOneLsb) {
  Message m = Make(Function::kTorqueCommand, 0x12);
  m.torque_command = {3.14159265, -12.3456, 201, CommandMode::kTorque};
  const Message out = RoundTrip(m, Receiver::kDevice);
  EXPECT_NEAR(out.torque_command.q_ref, 3.14159265, kPositionLsb / 2);
  EXPECT_NEAR(out.torque_command.tau, -12.3456, kCommandTorqueLsb / 2);
  EXPECT_EQ(out.torque_command.seq, 201);
  EXPECT_EQ(out.torque_command.mode, CommandMode::kTorque);
}

TEST(KinovaCodec, TorqueCommandCarriesTheDatasheetPeakTorquesOfBothActuatorSizes) {
  for (double tau : {30.5, -30.5, 6.8, -6.8, 32.767, -32.768}) {
    Message m = Make(Function::kTorqueCommand, 0x10);
    m.torque_command = {0.0, tau, 0, CommandMode::kTorque};
    EXPECT_NEAR(RoundTrip(m, Receiver::kDevice).torque_command.tau, tau, 1e-9) << tau;
  }
}

TEST(KinovaCodec, JointFeedbackRoundTripsWithinResolutionOverRandomValues) {
  std::mt19937 rng(1234);  // seeded: every random thing takes a seed
  std::uniform_real_distribution<double> q(-80.0, 80.0), dq(-8.0, 8.0), tau(-32.0, 32.0), temp(-20.0, 107.0);
  for (int i = 0; i < 2000; ++i) {
    Message m = Make(Function::kJointFeedback, kJointAddress[static_cast<std::size_t>(i % 4)]);
    m.joint_feedback = {q(rng),
                        dq(rng),
                        tau(rng),
                        temp(rng),
                        static_cast<JointMode>(i % 4),
                        false,
                        static_cast<uint8_t>(i % 4)};
    const JointFeedback out = RoundTrip(m, Receiver::kMaster).joint_feedback;
    ASSERT_NEAR(out.q, m.joint_feedback.q, kPositionLsb / 2 + 1e-12);
    ASSERT_NEAR(out.dq, m.joint_feedback.dq, kFeedbackVelocityLsb / 2 + 1e-12);
    ASSERT_NEAR(out.tau, m.joint_feedback.tau, kFeedbackTorqueLsb / 2 + 1e-12);
    ASSERT_NEAR(out.temperature, m.joint_feedback.temperature, 0.5 + 1e-12);
    ASSERT_EQ(out.mode, m.joint_feedback.mode);
    ASSERT_EQ(out.seq_echo, m.joint_feedback.seq_echo);
    ASSERT_FALSE(out.saturated);
  }
}

TEST(KinovaCodec, JointFeedbackClipsOutOfRangeMeasurementsAndFlagsThem) {
  Message m = Make(Function::kJointFeedback, 0x11);
  m.joint_feedback = {1.0, 0.1, 50.0, 30.0, JointMode::kTorque, false, 1};  // 50 N·m exceeds ±32.764
  const JointFeedback out = RoundTrip(m, Receiver::kMaster).joint_feedback;
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.tau, 8191 * kFeedbackTorqueLsb, 1e-9);
  EXPECT_NEAR(out.q, 1.0, kPositionLsb);  // the rest still arrives
}

TEST(KinovaCodec, EveryOtherMessageRoundTrips) {
  {
    Message m = Make(Function::kErrorReport, 0x13);
    m.error_report = {ErrorCode::kTorque, 1, 7, 31.25};
    const ErrorReport out = RoundTrip(m, Receiver::kMaster).error_report;
    EXPECT_EQ(out.code, ErrorCode::kTorque);
    EXPECT_EQ(out.mode, 1);
    EXPECT_EQ(out.count, 7);
    EXPECT_DOUBLE_EQ(out.detail, 31.25);
  }
  for (uint8_t code = 0; code <= kMaxErrorCode; ++code) {
    Message m = Make(Function::kErrorReport, 0x17);
    m.error_report = {static_cast<ErrorCode>(code), 3, 1, 0.0};
    EXPECT_EQ(RoundTrip(m, Receiver::kMaster).error_report.code, static_cast<ErrorCode>(code));
  }
  {
    Message m = Make(Function::kFingerCommand, 0x16);
    m.finger_command = {1.2345, 0.5, 9};
    const FingerCommand out = RoundTrip(m, Receiver::kDevice).finger_command;
    EXPECT_NEAR(out.q_target, 1.2345, kFingerPositionLsb / 2);
    EXPECT_NEAR(out.max_speed, 0.5, kFingerMaxSpeedLsb / 2);
    EXPECT_EQ(out.seq, 9);
  }
  {
    Message m = Make(Function::kFingerCommand, 0x18);
    m.finger_command = {kFingerClosedRad, 0.0, 0};
    EXPECT_NEAR(RoundTrip(m, Receiver::kDevice).finger_command.q_target, kFingerClosedRad, 1e-9);
  }
  {
    Message m = Make(Function::kFingerFeedback, 0x18);
    m.finger_feedback = {0.75, -0.2, 0.35, 41.0, JointMode::kFault, false, 2};
    const FingerFeedback out = RoundTrip(m, Receiver::kMaster).finger_feedback;
    EXPECT_NEAR(out.q, 0.75, kFingerPositionLsb / 2);
    EXPECT_NEAR(out.dq, -0.2, kFingerVelocityLsb / 2);
    EXPECT_NEAR(out.current, 0.35, kFingerCurrentLsb / 2);
    EXPECT_DOUBLE_EQ(out.temperature, 41.0);
    EXPECT_EQ(out.mode, JointMode::kFault);
    EXPECT_EQ(out.seq_echo, 2);
  }
  for (uint8_t a : {uint8_t{0x10}, uint8_t{0x17}}) {
    RoundTrip(Make(Function::kGetFeedback, a), Receiver::kDevice);
  }
  for (RequestedMode mode : {RequestedMode::kPosition, RequestedMode::kTorque}) {
    Message m = Make(Function::kModeSwitchRequest, 0x11);
    m.mode_switch_request.mode = mode;
    EXPECT_EQ(RoundTrip(m, Receiver::kDevice).mode_switch_request.mode, mode);
  }
  for (ModeSwitchResult r :
       {ModeSwitchResult::kRefused, ModeSwitchResult::kNowPosition, ModeSwitchResult::kNowTorque}) {
    Message m = Make(Function::kModeSwitchReply, 0x11);
    m.mode_switch_reply.result = r;
    EXPECT_EQ(RoundTrip(m, Receiver::kMaster).mode_switch_reply.result, r);
  }
  {
    Message m = Make(Function::kClearFault, 0x16);
    m.clear_fault.code = ErrorCode::kNone;
    EXPECT_EQ(RoundTrip(m, Receiver::kDevice).clear_fault.code, ErrorCode::kNone);
  }
  {
    Message m = Make(Function::kTorqueSafetyConfig, 0x13);
    m.torque_safety_config = {6.8, 0.9};
    const TorqueSafetyConfig out = RoundTrip(m, Receiver::kDevice).torque_safety_config;
    EXPECT_NEAR(out.max_torque, 6.8, 1e-6);  // float32 on the wire
    EXPECT_NEAR(out.speed_fraction, 0.9, 1e-7);
  }
  {
    Message m = Make(Function::kAck, 0x12);
    m.ack = {Function::kTorqueSafetyConfig, AckResult::kRejected};
    const Ack out = RoundTrip(m, Receiver::kMaster).ack;
    EXPECT_EQ(out.acked, Function::kTorqueSafetyConfig);
    EXPECT_EQ(out.result, AckResult::kRejected);
  }
}

TEST(KinovaCodec, ModeSwitchReplyCarriesTheRs485ValuesLittleEndian) {
  // 0x204 semantics: 0x101 = now torque (kinova.md §2.5). Little endian: bytes 01 01; 0x0001 → 01 00.
  Message m = Make(Function::kModeSwitchReply, 0x10);
  m.mode_switch_reply.result = ModeSwitchResult::kNowTorque;
  can_frame f;
  ASSERT_EQ(Encode(m, &f), CodecStatus::kOk);
  EXPECT_EQ(f.can_dlc, 2);
  EXPECT_EQ(f.data[0], 0x01);
  EXPECT_EQ(f.data[1], 0x01);
  m.mode_switch_reply.result = ModeSwitchResult::kNowPosition;
  ASSERT_EQ(Encode(m, &f), CodecStatus::kOk);
  EXPECT_EQ(f.data[0], 0x01);
  EXPECT_EQ(f.data[1], 0x00);
}

TEST(KinovaCodec, TorqueCommandBytesAreLittleEndianScaledIntegers) {
  Message m = Make(Function::kTorqueCommand, 0x10);
  m.torque_command = {1e-5, 0.002, 0x42, CommandMode::kTorque};  // raw q = 1, raw tau = 2
  can_frame f;
  ASSERT_EQ(Encode(m, &f), CodecStatus::kOk);
  const uint8_t expected[8] = {0x01, 0x00, 0x00, 0x02, 0x00, 0x42, 0x01, 0x00};
  EXPECT_EQ(std::memcmp(f.data, expected, 8), 0);
  m.torque_command.q_ref = -1e-5;  // int24 −1 = FF FF FF
  ASSERT_EQ(Encode(m, &f), CodecStatus::kOk);
  EXPECT_EQ(f.data[0], 0xFF);
  EXPECT_EQ(f.data[2], 0xFF);
  EXPECT_EQ(f.data[3], 0x02);
}

TEST(KinovaCodec, EncodeRefusesNonFiniteAndUnrepresentableCommands) {
  can_frame f;
  Message m = Make(Function::kTorqueCommand, 0x10);
  m.torque_command = {0.0, kNaN, 0, CommandMode::kTorque};
  EXPECT_EQ(Encode(m, &f), CodecStatus::kNotFinite);
  m.torque_command.tau = 40.0;  // above ±32.767
  EXPECT_EQ(Encode(m, &f), CodecStatus::kOutOfRange);
  m.torque_command = {100.0, 0.0, 0, CommandMode::kTorque};  // above ±83.886 rad
  EXPECT_EQ(Encode(m, &f), CodecStatus::kOutOfRange);
  m = Make(Function::kTorqueCommand, 0x16);  // a finger address
  m.torque_command = {0.0, 0.0, 0, CommandMode::kTorque};
  EXPECT_EQ(Encode(m, &f), CodecStatus::kBadAddress);
  m = Make(Function::kFingerCommand, 0x16);
  m.finger_command = {2.0, 0.0, 0};
  EXPECT_EQ(Encode(m, &f), CodecStatus::kOutOfRange);
  m = Make(Function::kTorqueSafetyConfig, 0x10);
  m.torque_safety_config = {0.0, 1.0};
  EXPECT_EQ(Encode(m, &f), CodecStatus::kOutOfRange);
  m = Make(static_cast<Function>(0x3F), 0x10);
  EXPECT_EQ(Encode(m, &f), CodecStatus::kUnknownFunction);
  m = Make(Function::kJointFeedback, 0x10);
  m.joint_feedback = {kNaN, 0, 0, 0, JointMode::kTorque, false, 0};
  EXPECT_EQ(Encode(m, &f), CodecStatus::kNotFinite);
}

can_frame ValidCommandFrame() {
  Message m = Make(Function::kTorqueCommand, 0x10);
  m.torque_command = {1.0, 1.0, 1, CommandMode::kTorque};
  can_frame f;
  EXPECT_EQ(Encode(m, &f), CodecStatus::kOk);
  return f;
}

TEST(KinovaCodec, BadFramesAreRejectedAndCountedPerKind) {
  CodecStats stats;
  Message out;
  auto decode = [&](const can_frame& f, Receiver r) { return DecodeCounted(f, r, &out, &stats); };

  can_frame f = ValidCommandFrame();
  EXPECT_EQ(decode(f, Receiver::kDevice), CodecStatus::kOk);

  can_frame wrong_dlc = f;
  wrong_dlc.can_dlc = 7;
  EXPECT_EQ(decode(wrong_dlc, Receiver::kDevice), CodecStatus::kWrongDlc);
  wrong_dlc.can_dlc = 15;  // beyond CAN_MAX_DLEN: a garbage length byte
  EXPECT_EQ(decode(wrong_dlc, Receiver::kDevice), CodecStatus::kWrongDlc);

  can_frame unknown = f;
  unknown.can_id = (0x3Fu << 5) | 0x10;
  EXPECT_EQ(decode(unknown, Receiver::kAny), CodecStatus::kUnknownFunction);

  can_frame bad_address = f;
  bad_address.can_id = CanId(Function::kTorqueCommand, 0x14);  // joint 5 does not exist on the 4-DoF arm
  EXPECT_EQ(decode(bad_address, Receiver::kDevice), CodecStatus::kBadAddress);

  can_frame extended = f;
  extended.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(decode(extended, Receiver::kDevice), CodecStatus::kFrameFormat);
  can_frame wide_id = f;  // identifier bits above the 11 of a standard frame, without the extended flag
  wide_id.can_id |= 1u << 11;
  EXPECT_EQ(decode(wide_id, Receiver::kDevice), CodecStatus::kFrameFormat);
  can_frame rtr = f;
  rtr.can_id |= CAN_RTR_FLAG;
  EXPECT_EQ(decode(rtr, Receiver::kDevice), CodecStatus::kFrameFormat);
  can_frame err = f;
  err.can_id = CAN_ERR_FLAG | 0x40;  // CAN_ERR_BUSOFF
  EXPECT_EQ(decode(err, Receiver::kDevice), CodecStatus::kErrorFrame);

  EXPECT_EQ(decode(f, Receiver::kMaster), CodecStatus::kWrongDirection);

  can_frame reserved = f;
  reserved.data[7] = 0x5A;
  EXPECT_EQ(decode(reserved, Receiver::kDevice), CodecStatus::kReservedNonZero);
  can_frame bad_mode = f;
  bad_mode.data[6] = 0x07;
  EXPECT_EQ(decode(bad_mode, Receiver::kDevice), CodecStatus::kBadField);

  // NaN in a float field: torque safety config with max torque = NaN bytes.
  Message cfg = Make(Function::kTorqueSafetyConfig, 0x10);
  cfg.torque_safety_config = {10.0, 1.0};
  can_frame nan_frame;
  ASSERT_EQ(Encode(cfg, &nan_frame), CodecStatus::kOk);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_frame.data, &nan, 4);
  EXPECT_EQ(decode(nan_frame, Receiver::kDevice), CodecStatus::kNotFinite);
  // Out of range float: max torque 500 N·m.
  const float big = 500.0f;
  std::memcpy(nan_frame.data, &big, 4);
  EXPECT_EQ(decode(nan_frame, Receiver::kDevice), CodecStatus::kOutOfRange);

  // Out of range scaled int: finger target beyond closed.
  Message fc = Make(Function::kFingerCommand, 0x16);
  fc.finger_command = {1.0, 0.0, 0};
  can_frame finger;
  ASSERT_EQ(Encode(fc, &finger), CodecStatus::kOk);
  finger.data[0] = 0xFF;
  finger.data[1] = 0x7F;  // 3.2767 rad
  EXPECT_EQ(decode(finger, Receiver::kDevice), CodecStatus::kOutOfRange);

  EXPECT_EQ(stats.decoded, 1u);
  EXPECT_EQ(stats.count(CodecStatus::kWrongDlc), 2u);
  EXPECT_EQ(stats.count(CodecStatus::kUnknownFunction), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kBadAddress), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kFrameFormat), 3u);
  EXPECT_EQ(stats.count(CodecStatus::kErrorFrame), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kWrongDirection), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kReservedNonZero), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kBadField), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kNotFinite), 1u);
  EXPECT_EQ(stats.count(CodecStatus::kOutOfRange), 2u);
  EXPECT_EQ(stats.rejected(), 14u);
  EXPECT_EQ(stats.warning[static_cast<std::size_t>(CodecStatus::kBadAddress)].last_can_id,
            CanId(Function::kTorqueCommand, 0x14));
}

TEST(KinovaCodec, RandomGarbageFramesNeverDecodeIntoOutOfContractValues) {
  // Fuzz: random ids, DLCs and bytes. Whatever decodes must satisfy the documented ranges.
  std::mt19937 rng(99);
  CodecStats stats;
  for (int i = 0; i < 200000; ++i) {
    can_frame f{};
    f.can_id = rng() & (i % 16 == 0 ? 0xFFFFFFFFu : CAN_SFF_MASK);
    f.can_dlc = static_cast<uint8_t>(rng() % 16);
    for (auto& b : f.data) b = static_cast<uint8_t>(rng());
    Message m;
    if (DecodeCounted(f, Receiver::kAny, &m, &stats) != CodecStatus::kOk) continue;
    switch (m.function) {
      case Function::kTorqueSafetyConfig:
        ASSERT_TRUE(m.torque_safety_config.max_torque > 0 && m.torque_safety_config.max_torque <= 100);
        ASSERT_TRUE(m.torque_safety_config.speed_fraction > 0 && m.torque_safety_config.speed_fraction <= 1);
        break;
      case Function::kErrorReport:
        ASSERT_TRUE(std::isfinite(m.error_report.detail));
        break;
      case Function::kFingerCommand:
        ASSERT_GE(m.finger_command.q_target, kFingerOpenRad);
        ASSERT_LE(m.finger_command.q_target, kFingerClosedRad + 1e-12);
        break;
      default:
        break;
    }
  }
  EXPECT_GT(stats.rejected(), 0u);
  EXPECT_GT(stats.decoded, 0u);
}

TEST(KinovaCodec, EncodeAndDecodeDoNotAllocate) {
  Message m = Make(Function::kTorqueCommand, 0x10);
  m.torque_command = {1.0, 2.0, 3, CommandMode::kTorque};
  can_frame f;
  Message out;
  CodecStats stats;
  ASSERT_EQ(Encode(m, &f), CodecStatus::kOk);  // warm up
  locomanip::test::AllocationGuard guard;
  for (int i = 0; i < 1000; ++i) {
    m.torque_command.seq = static_cast<uint8_t>(i);
    (void)Encode(m, &f);
    (void)DecodeCounted(f, Receiver::kDevice, &out, &stats);
    (void)DecodeCounted(f, Receiver::kMaster, &out, &stats);  // a rejection path too
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(stats.decoded, 1000u);
}

}  // namespace
}  // namespace locomanip::kinova
