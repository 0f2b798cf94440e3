// Claims about the world's set-up in the simulator: the ideal preset turns every model off (so the simulator
// runs the pre-world path; SimLockstep.IdealWorldIsBitIdenticalToNoWorld… checks the whole run), the leg
// command delay makes an accepted command act exactly d later and 0 keeps the old behaviour, and the friction
// draw and the arm armature reach the MuJoCo model (surfaces outrank the feet, the cart's wheels still
// outrank the surfaces).
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "config/loader/config_node.hpp"
#include "config/world/world_spec.hpp"
#include "drivers/go2/constants.hpp"
#include "locomanip/model/description.hpp"
#include "sim_test_support.hpp"
#include "tools/sim/leg_motors.hpp"
#include "tools/sim/physics.hpp"
#include "tools/sim/world/friction_draw.hpp"

namespace locomanip::sim {
namespace {

TEST(SimWorldIdeal, IdealPresetTurnsEveryModelOffAndRealisticDoesNot) {
  const config::WorldSpec ideal = config::LoadWorld(test::SourceDir() + "/config/worlds/ideal.yaml");
  EXPECT_TRUE(ideal.ideal());
  EXPECT_EQ(ideal.name, "ideal");
  const config::WorldSpec real = config::LoadWorld(test::SourceDir() + "/config/worlds/realistic.yaml");
  EXPECT_FALSE(real.ideal());
  EXPECT_TRUE(real.sensors.imu.enabled());
  EXPECT_TRUE(real.sensors.lowstate_link.enabled());
  EXPECT_TRUE(real.actuators.go2.enabled());
  ASSERT_TRUE(real.actuators.arm.armature.has_value());
  ASSERT_TRUE(real.terrain.friction_range.has_value());
}

// The controllers load model_armature when the world gives one (the robustness sweep's fixed model against a
// varied arm), else the arm's own armature; the simulator always builds the arm with `armature`.
TEST(SimWorldIdeal, ControllersLoadTheModelArmatureWhenGivenElseTheArmsOwn) {
  const config::WorldSpec same =
      config::ParseWorld("name: w\nactuators:\n  arm:\n    armature: [0.1, 0.1, 0.1, 0.02]\n", "same");
  ASSERT_TRUE(same.actuators.arm.controller_armature().has_value());
  EXPECT_DOUBLE_EQ((*same.actuators.arm.controller_armature())[0], 0.1);
  const config::WorldSpec mismatch = config::ParseWorld(
      "name: w\nactuators:\n  arm:\n    armature: [0.1, 0.1, 0.1, 0.02]\n    model_armature: [0.02, 0.02, "
      "0.02, 0.005]\n",
      "mismatch");
  EXPECT_DOUBLE_EQ((*mismatch.actuators.arm.armature)[0], 0.1);
  EXPECT_DOUBLE_EQ((*mismatch.actuators.arm.controller_armature())[0], 0.02);
  EXPECT_DOUBLE_EQ((*mismatch.actuators.arm.controller_armature())[3], 0.005);
  EXPECT_FALSE(mismatch.ideal());
  EXPECT_THROW(config::ParseWorld("name: w\nactuators:\n  arm:\n    model_armature: [1, 2]\n", "bad"),
               config::ConfigError);
}

go2::LowCmdImage Feedforward(float tau) {
  go2::LowCmdImage c = go2::CanonicalLowCmd();
  for (auto& m : c.motor_cmd) m.tau = tau;  // q = PosStopF, dq = VelStopF: pure feed-forward
  return c;
}

TEST(SimWorldIdeal, LegCommandDelayActsExactlyLater) {
  LegMotorConfig config;
  config.command_delay_ns = 3'000'000;
  LegMotors delayed(config);
  std::array<double, 12> q{}, dq{}, tau{};
  locomanip::test::AllocationGuard guard;
  delayed.Accept(Feedforward(2.0f), 0);
  EXPECT_TRUE(delayed.Compute(2'000'000, q, dq, &tau));  // not yet: still the start-up damping
  EXPECT_FALSE(delayed.Compute(3'000'000, q, dq, &tau));
  EXPECT_DOUBLE_EQ(tau[0], 2.0);
  // The timeout counts from the instant the command acted (3 ms), not from its arrival.
  EXPECT_FALSE(delayed.Compute(53'000'000, q, dq, &tau));
  EXPECT_TRUE(delayed.Compute(53'000'001, q, dq, &tau));
  EXPECT_EQ(guard.allocations(), 0u);

  LegMotors immediate;  // no delay: acts at once, as before the world existed
  immediate.Accept(Feedforward(2.0f), 0);
  EXPECT_FALSE(immediate.Compute(0, q, dq, &tau));
  EXPECT_DOUBLE_EQ(tau[0], 2.0);
}

const model::RobotDescription& Description() {
  static const model::RobotDescription d = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  return d;
}

TEST(SimWorldIdeal, FrictionDrawAndArmArmatureReachTheModel) {
  Scenario s;
  s.terrain = TerrainKind::kBlocks;
  model::RobotDescription as_built = Description();
  model::SetArmArmature(as_built, {0.02, 0.02, 0.02, 0.005});  // as locomanip-sim and the controllers do
  Physics physics(as_built, s, 4, 0.001);
  const world::FrictionDraw draw = world::DrawFrictions({0.4, 0.8}, 4, physics.scene().blocks.size());
  physics.ApplyTerrainFriction(draw);
  const mjModel* m = physics.model();
  const int ground = mj_name2id(m, mjOBJ_GEOM, "ground");
  const int foot = mj_name2id(m, mjOBJ_GEOM, Description().feet[0].name.c_str());
  EXPECT_EQ(m->geom_friction[3 * ground], draw.ground);
  EXPECT_GT(m->geom_priority[ground], m->geom_priority[foot]);
  EXPECT_EQ(m->geom_condim[ground], m->geom_condim[foot]);
  for (std::size_t b = 0; b < draw.blocks.size(); ++b) {
    const int g = mj_name2id(m, mjOBJ_GEOM, ("block_" + std::to_string(b)).c_str());
    EXPECT_EQ(m->geom_friction[3 * g], draw.blocks[b]);
    EXPECT_EQ(m->geom_priority[g], m->geom_priority[ground]);
  }
  EXPECT_DOUBLE_EQ(physics.arm_armature(0), 0.02);
  EXPECT_DOUBLE_EQ(physics.arm_armature(3), 0.005);
  // A mismatched draw is a set-up error, not a silent partial application.
  EXPECT_THROW(physics.ApplyTerrainFriction(world::DrawFrictions({0.4, 0.8}, 4, 3)), std::runtime_error);
}

}  // namespace
}  // namespace locomanip::sim
