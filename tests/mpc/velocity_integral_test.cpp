// The velocity integral of both NMPC front ends (mpc/velocity_integral.hpp, issue #7): integration of the
// heading-frame error, the anti-windup bound min(limit, standing_limit + ratio |v_cmd|), the clock guards,
// the leak, and the front end handing the corrected command to the NMPC. Behaviour only.
#include <gtest/gtest.h>

#include <cmath>

#include "alloc_guard.hpp"
#include "config/loader/config_node.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/front_end.hpp"
#include "locomanip/mpc/velocity_integral.hpp"

namespace locomanip::mpc {
namespace {

using V2 = Eigen::Vector2d;
constexpr double kDt = 1.0 / 60.0;

VelocityIntegralParameters Params(double gain, double limit, double ratio, double standing,
                                  double leak = 0.0) {
  VelocityIntegralParameters p;
  p.gain = gain;
  p.limit = limit;
  p.command_ratio = ratio;
  p.standing_limit = standing;
  p.leak_time = leak;
  return p;
}

TEST(VelocityIntegral, IntegratesTheErrorAtTheGainFromTheSecondCall) {
  VelocityIntegral vi(Params(2.0, 1.0, 10.0, 0.0));
  const V2 cmd(0.3, 0.0), meas(0.1, 0.05);
  EXPECT_TRUE(vi.Update(1.0, cmd, meas).isZero());  // the first call only arms the clock
  const int steps = 30;
  for (int i = 1; i <= steps; ++i) vi.Update(1.0 + i * kDt, cmd, meas);
  const V2 expected = 2.0 * steps * kDt * (cmd - meas);
  EXPECT_NEAR(vi.correction().x(), expected.x(), 1e-12);
  EXPECT_NEAR(vi.correction().y(), expected.y(), 1e-12);
}

TEST(VelocityIntegral, ClampsAtTheLimitAndAtTheCommandBound) {
  VelocityIntegral vi(Params(5.0, 0.25, 1.0, 0.03));
  double t = 0.0;
  // A robot that cannot move (blocked pull): the error is the whole command for 5 s.
  for (int i = 0; i < 300; ++i) vi.Update(t += kDt, V2(-0.22, 0.0), V2::Zero());
  EXPECT_NEAR(vi.correction().norm(), 0.25, 1e-12);  // min(0.25, 0.03 + 0.22)
  EXPECT_LT(vi.correction().x(), 0.0);
  // Released, command 0: the bound drops to standing_limit at once (no lurch backwards).
  vi.Update(t += kDt, V2::Zero(), V2(-0.1, 0.0));
  EXPECT_LE(vi.correction().norm(), 0.03 + 1e-12);
  // A fast command is bounded by the limit, not by the ratio.
  for (int i = 0; i < 300; ++i) vi.Update(t += kDt, V2(1.0, 0.0), V2::Zero());
  EXPECT_NEAR(vi.correction().x(), 0.25, 1e-12);
}

TEST(VelocityIntegral, ShrinksWithTheCommandOnARampDown) {
  VelocityIntegral vi(Params(5.0, 0.25, 1.0, 0.0));
  double t = 0.0;
  for (int i = 0; i < 120; ++i) vi.Update(t += kDt, V2(0.2, 0.0), V2(0.05, 0.0));
  ASSERT_NEAR(vi.correction().x(), 0.2, 1e-12);
  for (int i = 0; i < 60; ++i) {
    const double v = 0.2 * (1.0 - (i + 1) / 60.0);
    vi.Update(t += kDt, V2(v, 0.0), V2(0.05, 0.0));
    EXPECT_LE(vi.correction().norm(), v + 1e-12);
  }
  EXPECT_NEAR(vi.correction().norm(), 0.0, 1e-12);
}

TEST(VelocityIntegral, IgnoresGapsBackwardTimeAndNonFiniteMeasurements) {
  VelocityIntegral vi(Params(1.0, 1.0, 10.0, 1.0));
  vi.Update(0.0, V2(0.5, 0.0), V2::Zero());
  vi.Update(0.5, V2(0.5, 0.0), V2::Zero());  // a 0.5 s gap (stalled loop): re-arm only
  EXPECT_TRUE(vi.correction().isZero());
  vi.Update(0.4, V2(0.5, 0.0), V2::Zero());  // backwards
  EXPECT_TRUE(vi.correction().isZero());
  vi.Update(0.4 + kDt, V2(0.5, 0.0), V2(std::nan(""), 0.0));
  EXPECT_TRUE(vi.correction().allFinite());
  EXPECT_TRUE(vi.correction().isZero());
  vi.Update(0.4 + 2 * kDt, V2(0.5, 0.0), V2::Zero());
  EXPECT_NEAR(vi.correction().x(), 0.5 * kDt, 1e-12);
}

TEST(VelocityIntegral, LeaksWithoutErrorAndIsOffAtZeroGain) {
  VelocityIntegral vi(Params(1.0, 1.0, 10.0, 1.0, /*leak=*/0.5));
  double t = 0.0;
  for (int i = 0; i < 60; ++i) vi.Update(t += kDt, V2(0.5, 0.0), V2::Zero());
  const double b = vi.correction().x();
  ASSERT_GT(b, 0.0);
  for (int i = 0; i < 60; ++i) vi.Update(t += kDt, V2(0.5, 0.0), V2(0.5, 0.0));  // no error: decays
  EXPECT_LT(vi.correction().x(), 0.25 * b);
  VelocityIntegral off(Params(0.0, 1.0, 10.0, 1.0));
  for (int i = 0; i < 60; ++i) off.Update(i * kDt, V2(0.5, 0.0), V2::Zero());
  EXPECT_FALSE(off.enabled());
  EXPECT_TRUE(off.correction().isZero());
}

TEST(VelocityIntegral, ErrorIsTakenInTheHeadingFrameAndUpdateDoesNotAllocate) {
  VelocityIntegral vi(Params(1.0, 1.0, 10.0, 1.0));
  NmpcReference cmd;
  cmd.velocity = Vec3(0.4, 0.0, 0.0);
  const double yaw = 0.5 * M_PI;  // facing world +y
  // Moving at 0.1 m/s along world +y = 0.1 m/s forward in the heading frame: error (0.3, 0).
  NmpcReference out;
  {
    test::AllocationGuard guard;
    for (int i = 0; i <= 60; ++i) out = WithVelocityIntegral(vi, i * kDt, Vec3(0.0, 0.1, 0.0), yaw, cmd);
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_NEAR(vi.correction().x(), 0.3 * 60 * kDt, 1e-9);
  EXPECT_NEAR(vi.correction().y(), 0.0, 1e-9);
  EXPECT_NEAR(out.velocity.x(), 0.4 + vi.correction().x(), 1e-12);
  EXPECT_EQ(out.arm_q, cmd.arm_q);
}

TEST(VelocityIntegral, ConfigSectionIsReadAndCheckedNamingTheKey) {
  const NmpcConfig c = ParseNmpcConfig(
      "velocity_integral: {gain: 2.0, limit: 0.4, command_ratio: 0.5, standing_limit: 0.01, leak_time: "
      "3.0}\n",
      "vi.yaml");
  EXPECT_EQ(c.velocity_integral.gain, 2.0);
  EXPECT_EQ(c.velocity_integral.limit, 0.4);
  EXPECT_EQ(c.velocity_integral.command_ratio, 0.5);
  EXPECT_EQ(c.velocity_integral.standing_limit, 0.01);
  EXPECT_EQ(c.velocity_integral.leak_time, 3.0);
  try {
    ParseNmpcConfig("velocity_integral: {gain: -1}\n", "bad.yaml");
    FAIL() << "negative gain accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("velocity_integral.gain"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseNmpcConfig("velocity_integral: {gian: 1}\n", "typo.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace locomanip::mpc
