// Claims about the simulator as the lockstep clock master, with this test process playing the Go2 driver as a
// lockstep participant (cycle: wait for its turn at t, read LowState with tick t, send one LowCmd):
//   - every cycle sees exactly the LowState of its instant (tick = t / 1 ms) with a valid CRC, and the simulator
//     applies every LowCmd at the step it was sent in (no timeouts, all accepted);
//   - a command stops → the legs fall to damping exactly command-timeout (+ one step, + the LowState reporting the
//     torque of the previous step) later in SIMULATED time;
//   - two runs with the same seed and the same scripted driver end in bit-identical states; another seed does not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "daemon/runtime/lockstep_clock.hpp"
#include "drivers/go2/constants.hpp"
#include "drivers/go2/crc.hpp"
#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/frame.hpp"
#include "locomanip/model/description.hpp"
#include "sim_test_support.hpp"

namespace locomanip::sim {
namespace {

using test::Num;
using test::ReadSummary;
using test::SimProcess;
using test::TestStack;

std::array<double, 12> Nominal() { return model::LoadRobotDescription(model::DefaultRobotDescriptionPath()).nominal.leg_q; }

// The driver's side of one lockstep run. `command(t_ns, &cmd)` fills the command of the cycle at t and
// returns false to send nothing, or, with `reject_when_silent`, a frame with a broken CRC (taken by the
// simulator, so its wall-clock wait for the cycle's LowCmd ends at once, and rejected, so it is no command).
// Returns the ticks seen and the LowStates (one per cycle).
struct DriverRun {
  std::vector<go2::LowStateImage> states;
  uint64_t cycles = 0;
  uint64_t bad_states = 0;
  bool tick_mismatch = false;
};

template <class CommandFn>
DriverRun RunDriver(const std::string& stack, uint32_t domain, const std::string& name, int64_t period_ns,
                    CommandFn command, bool reject_when_silent = false) {
  DriverRun run;
  go2::Go2DdsConfig config;
  config.domain_id = domain;
  go2::Go2DdsParticipant participant(config);
  go2::LowCmdWriter writer(participant);
  go2::ReaderOptions ro = go2::DefaultReaderOptions<go2::LowStateImage>();
  ro.checks.head_and_level = true;
  ro.history_depth = 64;
  go2::LowStateReader reader(participant, ro);
  // Matched both ways BEFORE registering on the clock: time only starts once we are registered
  // (--lockstep-participants 1), so no LowCmd of ours can be lost to discovery.
  EXPECT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(30)));
  EXPECT_TRUE(reader.WaitForWriters(1, std::chrono::seconds(30)));
  runtime::LockstepClock clock(stack, name, period_ns, 0);
  go2::LowStateImage latest{};
  bool have = false;
  for (int64_t t = 0;; t += period_ns) {
    if (clock.WaitUntil(t) != runtime::WaitStatus::kOk) break;
    ++run.cycles;
    // The simulator published LowState(t) before advancing to t; it may still be in flight on loopback.
    const uint32_t want = static_cast<uint32_t>(t / 1'000'000);
    const int64_t deadline = runtime::MonotonicNowNs() + 30'000'000'000;  // a hang bound
    while ((!have || latest.tick < want) && runtime::MonotonicNowNs() < deadline) {
      reader.WaitForData(std::chrono::milliseconds(50));
      reader.TakeEach([&](const go2::LowStateImage& s) {
        latest = s;
        have = true;
      });
    }
    if (!have || latest.tick != want) run.tick_mismatch = true;
    run.states.push_back(latest);
    go2::LowCmdImage cmd = go2::CanonicalLowCmd();
    if (command(t, &cmd)) {
      writer.Write(cmd);
    } else if (reject_when_silent) {
      go2::StampHead(&cmd);
      go2::StampCrc(&cmd);
      cmd.crc ^= 0x1u;
      writer.WriteUnchecked(cmd);
    }
  }
  run.bad_states = reader.counters().bad_crc + reader.counters().bad_head + reader.counters().bad_level_flag;
  return run;
}

TEST(SimLockstep, CommandTimeoutFallsToDampingExactlyInSimulatedTime) {
  TestStack stack("to");
  const std::string scenario =
      test::WriteTempFile("hung_to.yaml", "name: hung\nbase: fixed\ninitial: {base_position_m: [0, 0, 0.6]}\n");
  const std::string summary = test::TestDir() + "/sim_to_summary.json";
  SimProcess sim({"--stack",
                  stack.name(),
                  "--clock",
                  "lockstep",
                  "--lockstep-participants",
                  "1",
                  "--dds-domain",
                  "84",
                  "--scenario",
                  scenario,
                  "--duration",
                  "0.3",
                  "--go2-driver-name",
                  "drv",
                  "--lockstep-command-wait",
                  "30",
                  "--command-timeout",
                  "0.05",
                  "--summary-json",
                  summary,
                  "--quiet"},
                 "sim_to");
  const std::array<double, 12> nominal = Nominal();
  constexpr int64_t kLastCommandNs = 199'000'000;
  const DriverRun run = RunDriver(
      stack.name(), 84, "drv", 1'000'000,
      [&](int64_t t, go2::LowCmdImage* c) {
        if (t > kLastCommandNs) return false;
        for (int i = 0; i < 12; ++i) {
          c->motor_cmd[i].q = static_cast<float>(nominal[static_cast<std::size_t>(i)]);
          c->motor_cmd[i].dq = 0;
          c->motor_cmd[i].kp = 30;
          c->motor_cmd[i].kd = 1;
        }
        // Motor 0 (FR hip): a pure feed-forward torque, so LowState's tau_est reads exactly 5 while
        // commanded.
        c->motor_cmd[0].q = go2::kPosStopF;
        c->motor_cmd[0].dq = go2::kVelStopF;
        c->motor_cmd[0].tau = 5.0f;
        return true;
      },
      /*reject_when_silent=*/true);
  ASSERT_EQ(sim.Wait(), 0) << sim.output();
  EXPECT_FALSE(run.tick_mismatch);
  ASSERT_GT(run.states.size(), 280u);
  uint32_t first_commanded = 0, first_damping = 0;
  for (const auto& s : run.states) {
    const bool commanded = s.motor_state[0].tau_est == 5.0f;
    if (commanded && first_commanded == 0) first_commanded = s.tick;
    if (!commanded && first_commanded != 0 && first_damping == 0) first_damping = s.tick;
  }
  // The first command (sent at t = 0) is applied during step 0 → 1 and reported by LowState tick 1.
  EXPECT_EQ(first_commanded, 1u);
  // Last command stamped at 199 ms; step t computes damping once t − 199 ms > 50 ms, i.e. t = 250 ms, and
  // LowState 251 reports that step's torque.
  EXPECT_EQ(first_damping, 251u);
  const auto s = ReadSummary(summary);
  EXPECT_EQ(Num(s, "command_timeouts_to_damping"), 1);
  EXPECT_EQ(Num(s, "lowcmd_accepted"), 200);
  // The cycles without a command (200 .. 299 ms) sent a rejected frame instead: counted, never applied, and
  // the simulator never had to give up waiting (its wall-clock wait, 30 s here, only bounds a hang: with
  // silent cycles and a short wait, a late frame on a loaded machine would have been counted as missing and
  // applied a step late).
  EXPECT_EQ(Num(s, "lowcmd_bad_crc"), 100);
  EXPECT_EQ(Num(s, "lockstep_cmd_timeouts"), 0);
}

// A scripted driver: a standing PD command with a slow sway of the thighs, a pure function of t.
bool Sway(const std::array<double, 12>& nominal, int64_t t, go2::LowCmdImage* c) {
  const double phase = std::sin(2 * M_PI * 1.5 * static_cast<double>(t) * 1e-9);
  for (int i = 0; i < 12; ++i) {
    c->motor_cmd[i].q = static_cast<float>(nominal[static_cast<std::size_t>(i)] + (i % 3 == 1 ? 0.15 * phase : 0.0));
    c->motor_cmd[i].dq = 0;
    c->motor_cmd[i].kp = 60;
    c->motor_cmd[i].kd = 5;
  }
  return true;
}

struct RunResult {
  std::map<std::string, std::string> summary;
  DriverRun driver;
};

RunResult LockstepRun(const std::string& tag, uint32_t domain, const std::string& seed,
                      const std::vector<std::string>& extra = {}) {
  TestStack stack(tag);
  // Blocks under the feet (region around the start), a push on the trunk: contacts and external forces in play.
  const std::string scenario = test::WriteTempFile(
      "det_" + tag + ".yaml",
      "name: det\nterrain: blocks\nblocks: {count: 20, region_x_m: [-0.4, 0.6], region_y_m: [-0.3, 0.3]}\n"
      "friction: 0.6\npushes:\n  - {force_n: [0, 25, 0], point: trunk, start_s: 0.3, duration_s: 0.1}\n");
  const std::string summary = test::TestDir() + "/sim_det_" + tag + ".json";
  std::vector<std::string> args = {"--stack",
                                   stack.name(),
                                   "--clock",
                                   "lockstep",
                                   "--lockstep-participants",
                                   "1",
                                   "--dds-domain",
                                   std::to_string(domain),
                                   "--scenario",
                                   scenario,
                                   "--seed",
                                   seed,
                                   "--duration",
                                   "0.6",
                                   "--summary-json",
                                   summary,
                                   "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  SimProcess sim(args, "sim_det_" + tag);
  const std::array<double, 12> nominal = Nominal();
  RunResult r;
  r.driver = RunDriver(stack.name(), domain, "go2-driver", 2'000'000,
                       [&](int64_t t, go2::LowCmdImage* c) { return Sway(nominal, t, c); });
  EXPECT_EQ(sim.Wait(), 0) << sim.output();
  r.summary = ReadSummary(summary);
  return r;
}

TEST(SimLockstep, SameSeedRunsWithAScriptedDriverAreBitIdenticalAndAnotherSeedIsNot) {
  const RunResult a = LockstepRun("da", 85, "11");
  const RunResult b = LockstepRun("db", 86, "11");
  const RunResult c = LockstepRun("dc", 87, "12");
  for (const RunResult* r : {&a, &b, &c}) {
    EXPECT_FALSE(r->driver.tick_mismatch);
    EXPECT_EQ(r->driver.bad_states, 0u);
    EXPECT_EQ(r->driver.cycles, 300u);  // 0.6 s at 500 Hz
    EXPECT_EQ(Num(r->summary, "lowcmd_accepted"), 300);
    EXPECT_EQ(Num(r->summary, "lockstep_cmd_timeouts"), 0);
    EXPECT_EQ(Num(r->summary, "steps"), 600);
  }
  EXPECT_EQ(a.summary.at("final_state_hash"), b.summary.at("final_state_hash"));
  EXPECT_NE(a.summary.at("final_state_hash"), c.summary.at("final_state_hash"));
  // The LowState streams the driver saw are identical too, sample for sample.
  ASSERT_EQ(a.driver.states.size(), b.driver.states.size());
  for (std::size_t i = 0; i < a.driver.states.size(); ++i)
    ASSERT_EQ(std::memcmp(&a.driver.states[i], &b.driver.states[i], sizeof(go2::LowStateImage)), 0) << i;
}

}  // namespace
}  // namespace locomanip::sim

namespace locomanip::sim {
namespace {

// The ideal world is no world: `--world config/worlds/ideal.yaml` gives the same final state and the same
// LowState stream, byte for byte, as no --world at all. The realistic world changes both, and its link model
// keeps the lockstep protocol intact (every cycle still finds the sample of its instant).
TEST(SimLockstep, IdealWorldIsBitIdenticalToNoWorldAndTheRealisticOneIsNot) {
  const std::string worlds = test::SourceDir() + "/config/worlds/";
  const RunResult none = LockstepRun("wn", 91, "11");
  const RunResult ideal = LockstepRun("wi", 92, "11", {"--world", worlds + "ideal.yaml"});
  const RunResult real = LockstepRun("wr", 93, "11", {"--world", worlds + "realistic.yaml"});
  for (const RunResult* r : {&none, &ideal, &real}) {
    EXPECT_FALSE(r->driver.tick_mismatch);
    EXPECT_EQ(r->driver.cycles, 300u);
    EXPECT_EQ(Num(r->summary, "lockstep_cmd_timeouts"), 0);
  }
  EXPECT_EQ(none.summary.at("final_state_hash"), ideal.summary.at("final_state_hash"));
  ASSERT_EQ(none.driver.states.size(), ideal.driver.states.size());
  for (std::size_t i = 0; i < none.driver.states.size(); ++i)
    ASSERT_EQ(std::memcmp(&none.driver.states[i], &ideal.driver.states[i], sizeof(go2::LowStateImage)), 0)
        << i;
  EXPECT_NE(none.summary.at("final_state_hash"), real.summary.at("final_state_hash"));
  std::printf("final state hash: no world %s, ideal %s, realistic %s\n",
              none.summary.at("final_state_hash").c_str(), ideal.summary.at("final_state_hash").c_str(),
              real.summary.at("final_state_hash").c_str());
}

}  // namespace
}  // namespace locomanip::sim
