// Go2 wireless remote decoding against known byte patterns (buttons little-endian, bit 0 = R1 … bit 15 =
// left; floats lx, rx, ry, L2, ly little-endian at bytes 4, 8, 12, 16, 20), garbage refused, and the remote
// source: sticks → velocity / yaw rate through config/teleop/go2_remote.yaml, garbage dropped (the last good
// sample stands until the timeout), a stale go2.state stops the base.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "alloc_guard.hpp"
#include "drivers/teleop/go2_remote.hpp"
#include "drivers/teleop/go2_remote_mapping.hpp"

namespace locomanip::teleop {
namespace {

// Writes the little-endian bytes of IEEE-754 float `bits` at offset.
void PutWord(uint8_t* b, int offset, uint32_t bits) {
  for (int i = 0; i < 4; ++i) b[offset + i] = static_cast<uint8_t>(bits >> (8 * i));
}

Go2RemoteMapping Mapping() {
  return Go2RemoteMapping::Load(std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) +
                                "/config/teleop/go2_remote.yaml");
}

TEST(TeleopGo2Remote, DecodesAKnownBytePattern) {
  uint8_t b[kGo2RemoteBytes] = {};
  b[0] = 0x55;  // head: not interpreted
  b[1] = 0x51;
  b[2] = 0x01 | 0x20;                                      // R1, L2
  b[3] = 0x01 | 0x10;                                      // A, up
  PutWord(b, 4, 0x3F000000);                               // lx = 0.5
  PutWord(b, 8, 0xBF800000);                               // rx = -1.0
  PutWord(b, 12, 0x3E800000);                              // ry = 0.25
  PutWord(b, 16, 0x00000000);                              // L2 = 0
  PutWord(b, 20, 0x3F400000);                              // ly = 0.75
  for (int i = 24; i < kGo2RemoteBytes; ++i) b[i] = 0xEE;  // unused tail
  Go2RemoteSample s;
  ASSERT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kOk);
  EXPECT_EQ(s.buttons, go2_button::kR1 | go2_button::kL2 | go2_button::kA | go2_button::kUp);
  EXPECT_EQ(s.lx, 0.5f);
  EXPECT_EQ(s.rx, -1.0f);
  EXPECT_EQ(s.ry, 0.25f);
  EXPECT_EQ(s.l2, 0.0f);
  EXPECT_EQ(s.ly, 0.75f);
  // Byte 3 bit 7 is "left", byte 2 bit 3 "select".
  b[2] = 0x08;
  b[3] = 0x80;
  ASSERT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kOk);
  EXPECT_EQ(s.buttons, go2_button::kSelect | go2_button::kLeft);
  // All zero (no remote paired, the simulator): a valid sample at rest.
  uint8_t zero[kGo2RemoteBytes] = {};
  ASSERT_EQ(DecodeGo2Remote(zero, &s), Go2RemoteStatus::kOk);
  EXPECT_EQ(s.ly, 0.0f);
}

TEST(TeleopGo2Remote, GarbageIsRefusedAndLeavesTheOutputUntouched) {
  uint8_t b[kGo2RemoteBytes] = {};
  Go2RemoteSample s;
  s.ly = 0.123f;
  PutWord(b, 20, 0x7FC00000);  // ly = NaN
  EXPECT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kNonFinite);
  PutWord(b, 20, 0x7F800000);  // +inf
  EXPECT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kNonFinite);
  PutWord(b, 20, 0x40000000);  // 2.0: beyond a stick's travel
  EXPECT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kOutOfRange);
  PutWord(b, 20, 0);
  PutWord(b, 8, 0xDEADBEEF);  // -6.3e18
  EXPECT_EQ(DecodeGo2Remote(b, &s), Go2RemoteStatus::kOutOfRange);
  EXPECT_EQ(s.ly, 0.123f);
}

class TeleopRemoteSource : public ::testing::Test {
 protected:
  void Sample(float lx, float rx, float ry, float ly, int64_t stamp) {
    std::memset(state.wireless_remote, 0, sizeof(state.wireless_remote));
    std::memcpy(state.wireless_remote + 4, &lx, 4);  // the test host is little-endian like the Go2
    std::memcpy(state.wireless_remote + 8, &rx, 4);
    std::memcpy(state.wireless_remote + 12, &ry, 4);
    std::memcpy(state.wireless_remote + 20, &ly, 4);
    ++state.header.seq;
    state.header.stamp_ns = stamp;
  }
  ipc::Go2State state{};
  Go2RemoteTeleop teleop{Mapping(), 50'000'000};
};

TEST_F(TeleopRemoteSource, SticksMapToVelocityAndYawRate) {
  Sample(-1.0f, -1.0f, 0.0f, 1.0f, 1'000'000);  // left stick up-left, right stick left
  TeleopCommand c = teleop.Update(true, state, 1'000'000);
  EXPECT_TRUE(teleop.active());
  EXPECT_DOUBLE_EQ(c.velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(c.velocity[1], 0.3);
  EXPECT_DOUBLE_EQ(c.yaw_rate, 0.8);
  EXPECT_DOUBLE_EQ(c.pitch, 0.0);
  EXPECT_DOUBLE_EQ(c.height, 0.30);
  EXPECT_DOUBLE_EQ(c.arm_q[2], 5.6);
  Sample(0.02f, 0.0f, 0.0f, 0.04f, 2'000'000);  // inside the 5 % deadband
  c = teleop.Update(true, state, 2'000'000);
  EXPECT_EQ(c.velocity[0], 0.0);
  EXPECT_EQ(c.velocity[1], 0.0);
}

TEST_F(TeleopRemoteSource, GarbageIsDroppedAndStaleStateStopsTheBase) {
  Sample(0.0f, 0.0f, 0.0f, 1.0f, 0);
  EXPECT_DOUBLE_EQ(teleop.Update(true, state, 0).velocity[0], 0.5);
  // A garbage sample: counted, dropped; the last good one stands while it is recent.
  Sample(0.0f, 0.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 20'000'000);
  TeleopCommand c = teleop.Update(true, state, 20'000'000);
  EXPECT_EQ(teleop.counters().garbage, 1u);
  EXPECT_DOUBLE_EQ(c.velocity[0], 0.5);
  EXPECT_TRUE(std::isfinite(c.velocity[0]));
  // Garbage for longer than the timeout (50 ms): stop.
  Sample(0.0f, 0.0f, 0.0f, 7.0f, 60'000'000);
  c = teleop.Update(true, state, 60'000'000);
  EXPECT_EQ(teleop.counters().garbage, 2u);
  EXPECT_FALSE(teleop.active());
  EXPECT_EQ(c.velocity[0], 0.0);
  // Good again, then go2.state goes stale: stop, whatever the last sample said.
  Sample(0.0f, -1.0f, 0.0f, 1.0f, 80'000'000);
  EXPECT_DOUBLE_EQ(teleop.Update(true, state, 80'000'000).yaw_rate, 0.8);
  c = teleop.Update(false, state, 200'000'000);
  EXPECT_FALSE(teleop.active());
  EXPECT_EQ(c.velocity[0], 0.0);
  EXPECT_EQ(c.yaw_rate, 0.0);
  EXPECT_DOUBLE_EQ(c.height, 0.30);  // height and arm stay where they were
  EXPECT_EQ(teleop.counters().samples, 4u);
}

TEST_F(TeleopRemoteSource, UpdateDoesNotAllocate) {
  double sum = 0;
  test::AllocationGuard guard;
  for (int k = 0; k < 1000; ++k) {
    Sample(0.0f, 0.0f, 0.0f, (k % 3 == 0) ? 9.0f : 0.5f, k * 2'000'000LL);
    sum += teleop.Update(true, state, k * 2'000'000LL).velocity[0];
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(sum, 0.0);
}

// config/teleop/go2_remote.yaml `estop: [L2, R2]`: both triggers held ask for the e-stop, one alone does not;
// a button name the remote does not have is a config error naming it.
TEST(TeleopGo2RemoteMapping, BothTriggersHeldAskForTheEStop) {
  const Go2RemoteMapping m = Mapping();
  EXPECT_EQ(m.estop_buttons, go2_button::kL2 | go2_button::kR2);
  Go2RemoteSample s;
  s.buttons = go2_button::kL2;
  EXPECT_FALSE(m.Map(s).estop);
  s.buttons = go2_button::kL2 | go2_button::kR2 | go2_button::kA;
  EXPECT_TRUE(m.Map(s).estop);
  try {
    Go2RemoteMapping::Parse(config::ConfigNode::LoadString("estop: [L2, Z9]\n", "e.yaml"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("\"Z9\""), std::string::npos) << e.what();
  }
}

TEST(TeleopGo2RemoteMapping, ConfigErrorsNameTheKey) {
  try {
    Go2RemoteMapping::Parse(
        config::ConfigNode::LoadString("axes:\n  vx: {stick: lz, scale: 0.5}\n", "r.yaml"));
    FAIL();
  } catch (const config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r.yaml:2: axes.vx.stick"), std::string::npos) << m;
    EXPECT_NE(m.find("\"lz\""), std::string::npos) << m;
    EXPECT_NE(m.find("one of none | lx | rx | ry | ly"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace locomanip::teleop
