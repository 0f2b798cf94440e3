// config/presets/robot_rt.yaml against config/robot.yaml: the simulator's deployment run with the preset asks
// each process for exactly the real-time settings the robot's deployment gives it, so `bench rt` and `bench
// faults
// --robot-bounds` measure the robot's settings and cannot drift from them when robot.yaml changes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon/supervisor/deployment_config.hpp"
#include "tools/common/preset.hpp"

namespace locomanip::tools {
namespace {

const std::string kConfigDir = LOCOMANIP_TEST_CONFIG_DIR;

daemon::DeploymentConfig SimWithPreset(const std::string& preset_name) {
  const Preset preset = LoadPreset(preset_name, kConfigDir + "/sim.yaml");
  daemon::VariableOverrides overrides;
  for (const auto& [name, value] : preset.variables) overrides[name] = value;
  return daemon::LoadDeploymentConfig(kConfigDir + "/sim.yaml", overrides);
}

const daemon::ProcessConfig* Find(const daemon::DeploymentConfig& d, const std::string& name) {
  for (const auto& p : d.processes)
    if (p.name == name) return &p;
  return nullptr;
}

TEST(RobotRtPreset, GivesEveryProcessOfTheRobotItsRobotSettings) {
  const daemon::DeploymentConfig robot = daemon::LoadDeploymentConfig(kConfigDir + "/robot.yaml");
  const daemon::DeploymentConfig sim = SimWithPreset("robot_rt");
  ASSERT_FALSE(robot.processes.empty());
  EXPECT_EQ(sim.supervisor.rt.fifo_priority, robot.supervisor.rt.fifo_priority);
  EXPECT_EQ(sim.supervisor.rt.lock_memory, robot.supervisor.rt.lock_memory);
  for (const auto& on_robot : robot.processes) {
    const daemon::ProcessConfig* in_sim = Find(sim, on_robot.name);
    ASSERT_NE(in_sim, nullptr) << on_robot.name << " of robot.yaml is not in sim.yaml";
    EXPECT_EQ(in_sim->rt.fifo_priority, on_robot.rt.fifo_priority) << on_robot.name;
    EXPECT_EQ(in_sim->rt.lock_memory, on_robot.rt.lock_memory) << on_robot.name;
  }
}

TEST(RobotRtPreset, PutsTheRobotsStandInAboveEveryProcessOfOurs) {
  const daemon::DeploymentConfig sim = SimWithPreset("robot_rt");
  const daemon::ProcessConfig* simulator = Find(sim, "sim");
  ASSERT_NE(simulator, nullptr);
  for (const auto& p : sim.processes)
    if (p.name != "sim") EXPECT_GT(simulator->rt.fifo_priority, p.rt.fifo_priority) << p.name;
  EXPECT_GT(simulator->rt.fifo_priority, sim.supervisor.rt.fifo_priority);
}

TEST(RobotRtPreset, WithoutItTheSimulatorsDeploymentStaysAtNormalPriority) {
  // The test's own premise: the preset is what changes the settings, not sim.yaml's defaults.
  const daemon::DeploymentConfig sim = daemon::LoadDeploymentConfig(kConfigDir + "/sim.yaml");
  for (const auto& p : sim.processes) EXPECT_EQ(p.rt.fifo_priority, 0) << p.name;
  EXPECT_EQ(sim.supervisor.rt.fifo_priority, 0);
}

}  // namespace
}  // namespace locomanip::tools
