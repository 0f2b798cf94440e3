// Claims at the Go2 wire level, against the real locomanip-sim process over Cyclone DDS on loopback (on the
// wall clock: only what holds under any scheduling is asserted, rates are printed; tests/README.md):
//   - it answers a driver: LowState with a valid CRC, head FE EF / level 0xFF, a strictly increasing tick,
//   and an
//     IMU quaternion (w first) and rpy equal to the ground truth orientation; the LowCmds are counted as
//     accepted;
//   - LowCmds with a bad CRC or a bad head are counted by kind and never move a motor;
//   - a bad scenario file stops it with exit status 2 and a message naming the key;
//   - it renders PNG frames offscreen, and opens a viewer window under xvfb-run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "drivers/go2/constants.hpp"
#include "drivers/go2/crc.hpp"
#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/frame.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "locomanip/model/description.hpp"
#include "sim_test_support.hpp"

namespace locomanip::sim {
namespace {

using test::Num;
using test::ReadSummary;
using test::SimProcess;
using test::TestStack;

constexpr const char* kHungRobot =
    "name: hung\nbase: fixed\ninitial: {base_position_m: [0, 0, 0.6], base_rpy_rad: [0.1, -0.2, 0.3]}\n";

std::array<double, 12> Nominal() { return model::LoadRobotDescription(model::DefaultRobotDescriptionPath()).nominal.leg_q; }

go2::LowCmdImage Hold(const std::array<double, 12>& q, float kp, float kd, double offset = 0) {
  go2::LowCmdImage c = go2::CanonicalLowCmd();
  for (int i = 0; i < 12; ++i) {
    c.motor_cmd[i].q = static_cast<float>(q[static_cast<std::size_t>(i)] + offset);
    c.motor_cmd[i].dq = 0;
    c.motor_cmd[i].kp = kp;
    c.motor_cmd[i].kd = kd;
  }
  return c;
}

struct Driver {
  explicit Driver(uint32_t domain) : participant(Config(domain)), writer(participant), reader(participant, Options()) {}
  static go2::Go2DdsConfig Config(uint32_t domain) {
    go2::Go2DdsConfig c;
    c.domain_id = domain;
    return c;
  }
  static go2::ReaderOptions Options() {
    go2::ReaderOptions o = go2::DefaultReaderOptions<go2::LowStateImage>();
    o.checks.head_and_level = true;  // our simulator stamps FE EF / 0xFF
    return o;
  }
  go2::Go2DdsParticipant participant;
  go2::LowCmdWriter writer;
  go2::LowStateReader reader;
};

// The simulator's counter `name` in its live health record (published every 100 ms); -1 until it has one.
double SimCounter(const ipc::LatestReader<ipc::ProcessHealth>& health, const char* name) {
  ipc::ProcessHealth h{};
  if (!health.Read(&h)) return -1;
  for (uint32_t i = 0; i < h.num_counters && i < ipc::kMaxHealthCounters; ++i)
    if (std::string(h.counters[i].name) == name) return static_cast<double>(h.counters[i].value);
  return -1;
}

// On the wall clock how many LowStates the simulator publishes in a given wall time, and how many of our
// commands its keep-last reader takes, depend on the scheduler (platform.md: processes stall for hundreds of
// ms under load). So the exchange runs until it has shown what is claimed (a hang bound of 60 s, never a
// timing claim), and the counts are checked for what holds under any schedule; the rates are printed.
TEST(SimWire, WallClockRoundTripHasValidFramesIncreasingTickAndImuMatchingTruth) {
  TestStack stack("rt");
  const std::string scenario = test::WriteTempFile("hung_rt.yaml", kHungRobot);
  const std::string summary = test::TestDir() + "/sim_rt_summary.json";
  SimProcess sim({"--stack", stack.name(), "--clock", "wall", "--dds-domain", "80", "--scenario", scenario,
                  "--summary-json", summary, "--duration", "0", "--quiet"},
                 "sim_rt");
  Driver d(80);
  ASSERT_TRUE(d.reader.WaitForWriters(1, std::chrono::seconds(30))) << sim.output();
  ASSERT_TRUE(d.writer.WaitForReaders(1, std::chrono::seconds(30)));
  ipc::LatestReader<ipc::ProcessHealth> sim_health(stack.name(), "health.sim");
  const go2::LowCmdImage cmd = Hold(Nominal(), 30, 1);
  std::vector<uint32_t> ticks;
  go2::LowStateImage last{};
  int sent = 0;
  const int64_t t0 = runtime::MonotonicNowNs();
  const int64_t give_up = t0 + 60'000'000'000;
  int64_t due = t0;
  // 300 LowStates received and at least one of our LowCmds accepted by the simulator.
  while ((ticks.size() < 300 || SimCounter(sim_health, "lowcmd_accepted") < 1) &&
         runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(due += 2'000'000);
    d.writer.Write(cmd);
    ++sent;
    d.reader.TakeEach([&](const go2::LowStateImage& s) {
      ticks.push_back(s.tick);
      last = s;
    });
  }
  const double seconds = static_cast<double>(runtime::MonotonicNowNs() - t0) * 1e-9;
  ipc::LatestReader<ipc::SimTruth> truth_reader(stack.name(), "sim.truth");
  ipc::SimTruth truth{};
  ASSERT_TRUE(truth_reader.Read(&truth));
  EXPECT_EQ(sim.Stop(), 0) << sim.output();

  const go2::WireCounters& c = d.reader.counters();
  ASSERT_GE(ticks.size(), 300u) << "the simulator did not answer within 60 s";
  EXPECT_EQ(c.bad_crc, 0u);
  EXPECT_EQ(c.bad_head + c.bad_level_flag + c.non_finite, 0u);
  EXPECT_EQ(c.tick_backwards, 0u);
  for (std::size_t i = 1; i < ticks.size(); ++i) ASSERT_GT(ticks[i], ticks[i - 1]) << i;
  // The hung base keeps its orientation (welded); LowState's IMU (float) and the truth (double) agree on it.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(last.imu_state.quaternion[i], truth.base_quat[i], 2e-4) << i;
  EXPECT_GT(last.imu_state.quaternion[0], 0.9f);  // w first
  EXPECT_NEAR(last.imu_state.rpy[0], 0.1, 1e-3);
  EXPECT_NEAR(last.imu_state.rpy[1], -0.2, 1e-3);
  EXPECT_NEAR(last.imu_state.rpy[2], 0.3, 1e-3);
  // Gravity in the accelerometer: |a| = 9.81 at rest.
  const float* a = last.imu_state.accelerometer;
  EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 9.81, 0.2);
  EXPECT_EQ(go2::CheckFrame(last, Driver::Options().checks), go2::FrameStatus::kOk);

  const auto s = ReadSummary(summary);
  std::printf(
      "[ stats    ] %.2f s: %d LowCmd sent, %.0f accepted by the simulator; %zu LowState received of %.0f "
      "published (%.0f Hz)\n",
      seconds, sent, Num(s, "lowcmd_accepted"), ticks.size(), Num(s, "lowstate_published"),
      Num(s, "lowstate_published") / seconds);
  RecordProperty("lowstate_published_hz", std::to_string(Num(s, "lowstate_published") / seconds));
  // Each command reaching the simulator is counted once (keep-last reads under load: see the test below).
  EXPECT_GE(Num(s, "lowcmd_accepted"), 1);
  EXPECT_LE(Num(s, "lowcmd_accepted"), sent);
  EXPECT_EQ(Num(s, "lowcmd_bad_crc"), 0);
  // Every LowState received was published, once: distinct ticks, no more than were written.
  EXPECT_GE(Num(s, "lowstate_published"), static_cast<double>(ticks.size()));
}

// The rejected frames ask for a pose 0.5 rad away from the good one, so any that were applied would pull the
// joints there. Which frames the simulator's keep-last reader takes depends on the scheduler (a CI run saw
// 457 of 500 good ones accepted), so no loss rate is asserted; instead each bad kind is sent, together with
// the good command, until the simulator has counted 50 of that kind — which therefore reached it and were
// judged — and throughout the joints stay on the good target. Its leg-command timeout is raised to 60 s: a
// stall of this sender under load would otherwise (rightly) make the simulator damp, which is not what is
// tested here (leg_motors_test is).
TEST(SimWire, BadCrcAndBadHeadCommandsAreCountedAndNeverApplied) {
  TestStack stack("bad");
  const std::string scenario = test::WriteTempFile("hung_bad.yaml", kHungRobot);
  const std::string summary = test::TestDir() + "/sim_bad_summary.json";
  SimProcess sim({"--stack", stack.name(), "--clock", "wall", "--dds-domain", "81", "--scenario", scenario,
                  "--summary-json", summary, "--duration", "0", "--quiet", "--command-timeout", "60"},
                 "sim_bad");
  Driver d(81);
  ASSERT_TRUE(d.reader.WaitForWriters(1, std::chrono::seconds(30))) << sim.output();
  ASSERT_TRUE(d.writer.WaitForReaders(1, std::chrono::seconds(30)));
  ipc::LatestReader<ipc::ProcessHealth> sim_health(stack.name(), "health.sim");
  const std::array<double, 12> target = Nominal();
  const go2::LowCmdImage good = Hold(target, 40, 1.5);
  go2::LowCmdImage bad_crc = Hold(target, 40, 1.5, 0.5);
  go2::StampHead(&bad_crc);
  go2::StampCrc(&bad_crc);
  bad_crc.crc ^= 0x10u;
  go2::LowCmdImage bad_head = Hold(target, 40, 1.5, 0.5);
  bad_head.head[0] = 0x00;
  go2::StampCrc(&bad_head);  // a correct CRC over the wrong head: only the head check catches it

  auto deviation = [&](const go2::LowStateImage& s) {
    double w = 0;
    for (int j = 0; j < 12; ++j)
      w = std::max(w, std::fabs(s.motor_state[j].q - target[static_cast<std::size_t>(j)]));
    return w;
  };
  const int64_t give_up = runtime::MonotonicNowNs() + 120'000'000'000;  // a hang bound
  int64_t due = runtime::MonotonicNowNs();
  int good_sent = 0;
  // 1. Good commands only, until the joints have held the target (gravity residual < 0.05 rad) for 300 ms of
  //    simulated time.
  uint32_t settled_since = 0;
  bool settled = false;
  while (!settled && runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(due += 2'000'000);
    d.writer.Write(good);
    ++good_sent;
    d.reader.TakeEach([&](const go2::LowStateImage& s) {
      if (deviation(s) >= 0.05) {
        settled_since = 0;
      } else if (settled_since == 0) {
        settled_since = s.tick;
      } else if (s.tick - settled_since >= 300) {
        settled = true;
      }
    });
  }
  ASSERT_TRUE(settled) << "the joints never settled on the good target\n" << sim.output();
  // 2. and 3. Good + bad-CRC, then good + bad-head, each until the simulator has rejected 50 more frames than
  // it
  //    had before (counted in its health record), while every LowState stays on the good target.
  double worst = 0;
  int states = 0, bad_crc_sent = 0, bad_head_sent = 0;
  auto exchange = [&](const go2::LowCmdImage& bad, int* bad_sent, double rejected_goal) {
    while (SimCounter(sim_health, "lowcmd_rejected") < rejected_goal && runtime::MonotonicNowNs() < give_up) {
      runtime::WallClock().WaitUntil(due += 2'000'000);
      d.writer.Write(good);
      ++good_sent;
      d.writer.WriteUnchecked(bad);
      ++*bad_sent;
      d.reader.TakeEach([&](const go2::LowStateImage& s) {
        worst = std::max(worst, deviation(s));
        ++states;
      });
    }
  };
  const double rejected_before = std::max(0.0, SimCounter(sim_health, "lowcmd_rejected"));
  EXPECT_EQ(rejected_before, 0.0);
  exchange(bad_crc, &bad_crc_sent, 50);
  // Bad-CRC frames still in flight may be counted after this point: the bad-head phase waits for 50 beyond
  // all that were sent.
  exchange(bad_head, &bad_head_sent, bad_crc_sent + 50);
  EXPECT_EQ(sim.Stop(), 0) << sim.output();
  std::printf(
      "[ stats    ] good %d, bad CRC %d, bad head %d sent; %d LowStates while bad frames flowed, worst "
      "deviation %.4f rad\n",
      good_sent, bad_crc_sent, bad_head_sent, states, worst);
  EXPECT_GT(states, 0);
  EXPECT_LT(worst, 0.05);  // still on the good target (gravity residual only)
  const auto s = ReadSummary(summary);
  // Every frame that reaches the simulator is counted once, in the right bin, never more; at least 50 of each
  // bad kind reached it (the phases above ran until they had).
  EXPECT_GE(Num(s, "lowcmd_bad_crc"), 50);
  EXPECT_LE(Num(s, "lowcmd_bad_crc"), bad_crc_sent);
  EXPECT_GE(Num(s, "lowcmd_bad_head"), 50);
  EXPECT_LE(Num(s, "lowcmd_bad_head"), bad_head_sent);
  EXPECT_EQ(Num(s, "lowcmd_bad_level_flag") + Num(s, "lowcmd_non_finite"), 0);
  EXPECT_GE(Num(s, "lowcmd_accepted"), 1);
  EXPECT_LE(Num(s, "lowcmd_accepted"), good_sent);
}

TEST(SimWire, BadScenarioFileExitsWithStatus2NamingTheKey) {
  TestStack stack("scn");
  const std::string scenario = test::WriteTempFile("mountains.yaml", "name: bad\nterrain: mountains\n");
  SimProcess sim({"--stack", stack.name(), "--scenario", scenario, "--duration", "1"}, "sim_scn");
  EXPECT_EQ(sim.Wait(), 2);
  const std::string out = sim.output();
  EXPECT_NE(out.find("terrain: value \"mountains\" is not one of the choices"), std::string::npos) << out;
  EXPECT_NE(out.find("mountains.yaml"), std::string::npos) << out;
}

// Two commanders on the simulator's domain (issue #19 point 2): our "driver" alone until the simulator has
// accepted one of its commands (so it is the first writer seen), then a second participant's LowCmd writer
// alongside it until the simulator has accepted 200 more. The summary counts both writers and the second's
// samples; the first writer's own are never counted as foreign. Domain 224: no other test uses it.
TEST(SimWire, ASecondLowCmdWriterIsCountedInTheSummary) {
  TestStack stack("two");
  const std::string scenario = test::WriteTempFile("hung_two.yaml", kHungRobot);
  const std::string summary = test::TestDir() + "/sim_two_summary.json";
  SimProcess sim({"--stack", stack.name(), "--clock", "wall", "--dds-domain", "224", "--scenario", scenario,
                  "--summary-json", summary, "--duration", "0", "--quiet", "--command-timeout", "60"},
                 "sim_two");
  Driver d(224);
  go2::Go2DdsParticipant other_participant(Driver::Config(224));
  go2::LowCmdWriter other(other_participant);
  ASSERT_TRUE(d.writer.WaitForReaders(1, std::chrono::seconds(30))) << sim.output();
  ASSERT_TRUE(other.WaitForReaders(1, std::chrono::seconds(30))) << sim.output();
  ipc::LatestReader<ipc::ProcessHealth> sim_health(stack.name(), "health.sim");
  const go2::LowCmdImage cmd = Hold(Nominal(), 30, 1);
  const int64_t give_up = runtime::MonotonicNowNs() + 60'000'000'000;
  int64_t due = runtime::MonotonicNowNs();
  while (SimCounter(sim_health, "lowcmd_accepted") < 1 && runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(due += 2'000'000);
    d.writer.Write(cmd);
  }
  const double accepted_alone = SimCounter(sim_health, "lowcmd_accepted");
  ASSERT_GE(accepted_alone, 1) << "the simulator never accepted the first writer's command";
  uint64_t other_sent = 0;
  while (SimCounter(sim_health, "lowcmd_accepted") < accepted_alone + 200 &&
         runtime::MonotonicNowNs() < give_up) {
    runtime::WallClock().WaitUntil(due += 2'000'000);
    d.writer.Write(cmd);
    other.Write(cmd);
    ++other_sent;
  }
  EXPECT_EQ(sim.Stop(), 0) << sim.output();
  const auto s = ReadSummary(summary);
  EXPECT_EQ(Num(s, "lowcmd_writers_seen"), 2);
  EXPECT_GE(Num(s, "lowcmd_samples_from_other_writers"), 1);
  EXPECT_LE(Num(s, "lowcmd_samples_from_other_writers"), static_cast<double>(other_sent))
      << "the first writer's samples were counted as another's";
  std::printf(
      "[ stats    ] second writer: %llu sent, %.0f received by the simulator; %.0f LowCmds received\n",
      static_cast<unsigned long long>(other_sent), Num(s, "lowcmd_samples_from_other_writers"),
      Num(s, "lowcmd_received"));
}

TEST(SimWire, RecordFramesWritesPngsOffscreen) {
  TestStack stack("png");
  const std::string dir = test::TestDir() + "/sim_frames_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const std::string summary = test::TestDir() + "/sim_png_summary.json";
  SimProcess sim({"--stack", stack.name(), "--clock", "lockstep", "--dds-domain", "82", "--duration", "0.1",
                  "--record-frames", dir, "--video-size", "320x240", "--summary-json", summary},
                 "sim_png");
  ASSERT_EQ(sim.Wait(), 0) << sim.output();
  const auto s = ReadSummary(summary);
  if (s.at("render_backend") == "failed") GTEST_SKIP() << "no offscreen GL here: " << sim.output();
  RecordProperty("backend", s.at("render_backend"));
  EXPECT_GE(Num(s, "video_frames"), 3);  // 0.1 s at 30 fps, none dropped in lockstep
  EXPECT_EQ(Num(s, "video_frames_dropped"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_000000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_000002.png"));
}

TEST(SimWire, ViewerOpensAWindowUnderXvfb) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  TestStack stack("view");
  const std::string summary = test::TestDir() + "/sim_view_summary.json";
  std::filesystem::remove(summary);
  const std::string cmd = "xvfb-run -a " + test::BinDir() + "/locomanip-sim --stack " + stack.name() +
                          " --clock wall --dds-domain 83 --duration 1 --viewer --summary-json " + summary +
                          " > " + test::TestDir() + "/sim_view.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto s = ReadSummary(summary);
  EXPECT_EQ(s.at("render_backend"), "glfw");
  EXPECT_GE(Num(s, "video_frames"), 1);
}

}  // namespace
}  // namespace locomanip::sim
