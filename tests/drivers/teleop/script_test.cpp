// The scripted source: linear interpolation between keyframes, carry-over of unspecified fields from the
// previous keyframe (first keyframe: NmpcReference's defaults), hold before the first and after the last,
// steps at equal times, the shipped scripts, configuration errors that name file, line, key path, value and
// expectation, and an allocation-free Sample.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "alloc_guard.hpp"
#include "drivers/teleop/script.hpp"

namespace locomanip::teleop {
namespace {

ScriptTrajectory FromText(const std::string& yaml) {
  return ScriptTrajectory::Parse(config::ConfigNode::LoadString(yaml, "test.yaml"));
}

std::string ErrorOf(const std::string& yaml) {
  try {
    FromText(yaml);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string ConfigDir() {
  return std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) + "/config/teleop/";
}

TEST(TeleopScript, InterpolatesLinearlyBetweenKeyframes) {
  const auto s = FromText(R"(keyframes:
  - {t: 1, velocity: [0, 0], yaw_rate: 0, height: 0.30, pitch: 0, arm_q: [0, 3.8, 5.6, 0], gripper: 0}
  - {t: 3, velocity: [1.0, -0.4], yaw_rate: 0.8, height: 0.26, pitch: 0.2, arm_q: [1, 3.0, 5.0, -1], gripper: 1}
)");
  const TeleopCommand c = s.Sample(1.5);  // a quarter of the way
  EXPECT_DOUBLE_EQ(c.velocity[0], 0.25);
  EXPECT_DOUBLE_EQ(c.velocity[1], -0.1);
  EXPECT_DOUBLE_EQ(c.yaw_rate, 0.2);
  EXPECT_DOUBLE_EQ(c.height, 0.29);
  EXPECT_DOUBLE_EQ(c.pitch, 0.05);
  EXPECT_DOUBLE_EQ(c.arm_q[0], 0.25);
  EXPECT_DOUBLE_EQ(c.arm_q[1], 3.6);
  EXPECT_DOUBLE_EQ(c.arm_q[2], 5.45);
  EXPECT_DOUBLE_EQ(c.arm_q[3], -0.25);
  EXPECT_DOUBLE_EQ(c.gripper, 0.25);
  // Before the first keyframe its values hold; after the last, the last values hold.
  EXPECT_DOUBLE_EQ(s.Sample(0.0).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(s.Sample(3.0).velocity[0], 1.0);
  EXPECT_DOUBLE_EQ(s.Sample(1e5).yaw_rate, 0.8);
  EXPECT_DOUBLE_EQ(s.Sample(1e5).gripper, 1.0);
}

TEST(TeleopScript, UnspecifiedFieldsCarryOverAndStartFromTheNmpcDefaults) {
  const auto s = FromText(R"(keyframes:
  - {t: 0}
  - {t: 2, velocity: [0.4, 0]}
  - {t: 4, height: 0.25}
  - {t: 6, yaw_rate: 0.5}
)");
  const auto& k = s.keyframes();
  ASSERT_EQ(k.size(), 4u);
  // First keyframe: mpc::NmpcReference defaults (height 0.30, arm (0, 3.8, 5.6, 0)), gripper open.
  EXPECT_DOUBLE_EQ(k[0].command.velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(k[0].command.height, 0.30);
  EXPECT_DOUBLE_EQ(k[0].command.arm_q[0], 0.0);
  EXPECT_DOUBLE_EQ(k[0].command.arm_q[1], 3.8);
  EXPECT_DOUBLE_EQ(k[0].command.arm_q[2], 5.6);
  EXPECT_DOUBLE_EQ(k[0].command.arm_q[3], 0.0);
  EXPECT_DOUBLE_EQ(k[0].command.gripper, 0.0);
  // Later keyframes keep what they do not say.
  EXPECT_DOUBLE_EQ(k[2].command.velocity[0], 0.4);  // carried from t = 2
  EXPECT_DOUBLE_EQ(k[2].command.height, 0.25);
  EXPECT_DOUBLE_EQ(k[3].command.velocity[0], 0.4);
  EXPECT_DOUBLE_EQ(k[3].command.height, 0.25);
  EXPECT_DOUBLE_EQ(k[3].command.yaw_rate, 0.5);
  // Between 2 and 4 s the velocity is constant (carried), the height ramps.
  EXPECT_DOUBLE_EQ(s.Sample(3.0).velocity[0], 0.4);
  EXPECT_DOUBLE_EQ(s.Sample(3.0).height, 0.275);
  EXPECT_DOUBLE_EQ(s.Sample(5.0).yaw_rate, 0.25);
}

TEST(TeleopScript, EqualTimesMakeAStepThatAppliesFromItsInstant) {
  const auto s = FromText(R"(keyframes:
  - {t: 0, velocity: [0.5, 0]}
  - {t: 2}
  - {t: 2, velocity: [0, 0]}
)");
  EXPECT_DOUBLE_EQ(s.Sample(1.999).velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(s.Sample(2.0).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(s.Sample(2.5).velocity[0], 0.0);
}

TEST(TeleopScript, ShippedTrotForwardStandsRampsHoldsAndStops) {
  const auto s = ScriptTrajectory::Load(ConfigDir() + "trot_forward.yaml");
  EXPECT_DOUBLE_EQ(s.Sample(0.0).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(s.Sample(2.9).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(s.Sample(4.0).velocity[0], 0.25);
  EXPECT_DOUBLE_EQ(s.Sample(5.0).velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(s.Sample(29.99).velocity[0], 0.5);
  EXPECT_DOUBLE_EQ(s.Sample(30.0).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(s.Sample(100.0).velocity[0], 0.0);
  for (double t : {0.0, 4.0, 20.0, 40.0}) {
    const TeleopCommand c = s.Sample(t);
    EXPECT_DOUBLE_EQ(c.velocity[1], 0.0);
    EXPECT_DOUBLE_EQ(c.yaw_rate, 0.0);
    EXPECT_DOUBLE_EQ(c.height, 0.27);  // the nominal stance's CoM height, set in the script
    EXPECT_DOUBLE_EQ(c.arm_q[1], 3.8);
  }
  const auto stand = ScriptTrajectory::Load(ConfigDir() + "stand.yaml");
  EXPECT_DOUBLE_EQ(stand.Sample(7.0).velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(stand.Sample(7.0).height, 0.30);
}

TEST(TeleopScript, ConfigErrorsNameFileLineKeyPathValueAndExpectation) {
  // Out of range: file, line, key path with index, the value, the range.
  const std::string range = ErrorOf("keyframes:\n  - {t: 0}\n  - {t: 1, velocity: [0.2, 9]}\n");
  EXPECT_NE(range.find("test.yaml:3"), std::string::npos) << range;
  EXPECT_NE(range.find("keyframes[1].velocity[1]"), std::string::npos) << range;
  EXPECT_NE(range.find("\"9\""), std::string::npos) << range;
  EXPECT_NE(range.find("expected a number in [-2, 2]"), std::string::npos) << range;
  // Not a number.
  const std::string nan = ErrorOf("keyframes:\n  - {t: soon}\n");
  EXPECT_NE(nan.find("keyframes[0].t"), std::string::npos) << nan;
  EXPECT_NE(nan.find("\"soon\" is not a number"), std::string::npos) << nan;
  // Misspelt key.
  const std::string typo = ErrorOf("keyframes:\n  - {t: 0, yawrate: 0.2}\n");
  EXPECT_NE(typo.find("keyframes[0].yawrate: unknown key"), std::string::npos) << typo;
  // Time going backwards.
  const std::string back = ErrorOf("keyframes:\n  - {t: 2}\n  - {t: 1}\n");
  EXPECT_NE(back.find("test.yaml:3"), std::string::npos) << back;
  EXPECT_NE(back.find("keyframes[1].t"), std::string::npos) << back;
  EXPECT_NE(back.find("non-decreasing"), std::string::npos) << back;
  // Wrong list length, missing t, missing keyframes, empty list, a third keyframe at one instant.
  EXPECT_NE(ErrorOf("keyframes:\n  - {t: 0, arm_q: [0, 1, 2]}\n").find("keyframes[0].arm_q"),
            std::string::npos);
  EXPECT_NE(ErrorOf("keyframes:\n  - {velocity: [0, 0]}\n").find("keyframes[0].t: required key is missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf("frames: []\n").find("keyframes: required key is missing"), std::string::npos);
  EXPECT_NE(ErrorOf("keyframes: []\n").find("non-empty list"), std::string::npos);
  EXPECT_NE(ErrorOf("keyframes:\n  - {t: 1}\n  - {t: 1}\n  - {t: 1}\n").find("at most two keyframes"),
            std::string::npos);
  // Gripper and height ranges.
  EXPECT_NE(ErrorOf("keyframes:\n  - {t: 0, gripper: 2}\n").find("keyframes[0].gripper"), std::string::npos);
  EXPECT_NE(ErrorOf("keyframes:\n  - {t: 0, height: 30}\n").find("keyframes[0].height"), std::string::npos);
  // A missing file names the file.
  try {
    ScriptTrajectory::Load("/nonexistent/script.yaml");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/script.yaml"), std::string::npos);
  }
}

TEST(TeleopScript, SampleDoesNotAllocate) {
  const auto s = ScriptTrajectory::Load(ConfigDir() + "trot_forward.yaml");
  double sum = 0;
  test::AllocationGuard guard;
  for (int k = 0; k < 2000; ++k) sum += s.Sample(k * 0.02).velocity[0];
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace locomanip::teleop
