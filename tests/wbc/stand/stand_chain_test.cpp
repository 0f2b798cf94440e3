// The first controller through the whole chain, on real processes under the supervisor and the lockstep clock:
// simulator → DDS rt/lowstate → Go2 driver → go2.state → stand controller → go2.command → driver → DDS rt/lowcmd →
// simulator, with the arm held through the Kinova CAN chain. From lying, the robot stands up and must then stay at
// the height the kinematics predict for the stance (±1 cm) for 10 s, without any body contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dds_domain.hpp"
#include "deployment_edit.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/multibody.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

// Trunk height above flat ground with the legs at q_legs and the arm in its carry pose: the lowest foot sphere
// (r = 0.022 m) touching z = 0, trunk level.
double StanceHeight(const std::array<double, 12>& q_legs) {
  const auto description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  const auto robot = model::BuildRobotModel(description);
  model::Data<double, 16> data(robot);
  auto q = model::Neutral<double, 16>();
  for (int i = 0; i < 12; ++i) q(7 + i) = q_legs[static_cast<std::size_t>(i)];
  const double carry[4] = {0, 3.8, 5.6, 0};
  for (int j = 0; j < 4; ++j) q(19 + j) = carry[j];
  model::ForwardKinematics(robot, data, q);
  double lowest = 1e9;
  for (const char* foot : {"FR_foot", "FL_foot", "RR_foot", "RL_foot"})
    lowest = std::min(lowest, model::FramePosition(robot, data, robot.FrameId(foot)).z());
  return -lowest + 0.022;
}

TEST(StandChain, RobotStandsUpAndHoldsTheKinematicHeightWithinOneCentimetreForTenSeconds) {
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  // Lockstep: the run is a function of simulated time; the supervisor's wall-clock verdicts (hang, eviction,
  // start-up, the gates' supervisor staleness) only bound a hang, so that the final mode asserted below,
  // RUNNING, and the stand-up itself do not depend on the machine's load (deployment_edit.hpp).
  StackHarness h(WithoutWallClockVerdicts(SimulatedStandDeployment(domain, 120),
                                          {"go2-driver", "kinova-driver", "stand"}));
  h.Start();
  // Attach once the supervisor has published its status (its start-up reclaim of stale segments is over) and
  // before the stack is armed, when simulated time starts, so the lying start is seen.
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return s.running; }, 120)) << h.Log();
  ipc::LatestReader<ipc::SimTruth> truth(h.stack(), "sim.truth");
  const double expected = StanceHeight({0, 0.9, -1.8, 0, 0.9, -1.8, 0, 0.9, -1.8, 0, 0.9, -1.8});
  double zmin = 1e9, zmax = -1e9, start_z = 0, max_tilt = 0;
  int samples = 0;
  bool body_contact = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  ipc::SimTruth t{};
  double last_time = -1;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!truth.Read(&t)) continue;
    if (t.sim_time_s == last_time) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    last_time = t.sim_time_s;
    if (start_z == 0 && t.sim_time_s < 0.3) start_z = t.base_position[2];  // still lying (stand-up takes 2 s)
    if (t.sim_time_s >= 4.0) {  // 2 s stand-up + 2 s to settle, then the 10 s hold
      zmin = std::min(zmin, t.base_position[2]);
      zmax = std::max(zmax, t.base_position[2]);
      const double w = t.base_quat[0], x = t.base_quat[1], y = t.base_quat[2], z = t.base_quat[3];
      const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
      const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
      max_tilt = std::max({max_tilt, std::fabs(roll), std::fabs(pitch)});
      body_contact |= t.body_ground_contact != 0;
      ++samples;
    }
    if (t.sim_time_s >= 14.0) break;
  }
  tools::StackSnapshot s;
  h.WaitFor([](const auto& snap) { return snap.running; }, 60, &s);
  std::printf("stance height: expected %.4f m (kinematics), held %.4f .. %.4f m over t = 4..14 s (%d samples), "
              "start %.4f m, max |roll|,|pitch| %.4f rad, final mode %s\n",
              expected, zmin, zmax, samples, start_z, max_tilt, ipc::ToString(s.status.mode));
  ASSERT_GE(t.sim_time_s, 14.0) << "simulated time did not reach 14 s\n" << h.Log();
  EXPECT_GT(samples, 100);
  EXPECT_LT(start_z, expected - 0.1) << "the scenario must start lying";
  EXPECT_NEAR(zmin, expected, 0.01);
  EXPECT_NEAR(zmax, expected, 0.01);
  EXPECT_LT(max_tilt, 0.05);
  EXPECT_FALSE(body_contact);
  // No fault all along: with the wall-clock verdicts bounding only a hang, nothing but a real failure (a
  // crash, a process reporting a fault, a stale channel in simulated time) can leave RUNNING.
  EXPECT_EQ(s.status.mode, ipc::SafetyMode::kRunning) << s.status.reason;
}

}  // namespace
}  // namespace locomanip::test
