// locomanip-teleop as a process. The test is the lockstep clock master (as tests/daemon/clock_test.cpp): it
// starts the real executable with --clock lockstep on the shipped config/teleop/trot_forward.yaml, advances
// simulated time one teleop period (20 ms) at a time and after every step reads "reference": exactly one new
// message per cycle, stamped with that instant, carrying the script's value at that instant (stand 3 s, ramp
// to 0.5 m/s by 5 s, hold, 0 from 30 s). Deterministic by construction: nothing depends on wall time. Also
// the remote source fed go2.state by the test, the joystick source on a stand-in FIFO device, and a malformed
// script making the process exit with an error naming file, line and key path before it joins the clock.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/joystick.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/runtime/lockstep_clock.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/segment.hpp"
#include "read_file.hpp"

namespace locomanip::test {
namespace {

std::string Bin() {
  return std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-teleop";
}
std::string Source() {
  return std::getenv("LOCOMANIP_SOURCE_DIR");
}

pid_t Spawn(std::vector<std::string> args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Starts locomanip-teleop on the lockstep clock of `stack` with `args` and returns once its first cycle (due
// at 0) waits, so that time can start — as a supervised start does.
pid_t StartLockstepTeleop(runtime::LockstepMaster& master, const std::string& stack,
                          std::vector<std::string> args, const std::string& log) {
  std::vector<std::string> all{Bin(), "--stack", stack, "--clock", "lockstep", "--rate", "50"};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = Spawn(all, log);
  EXPECT_TRUE(master.WaitForParticipants(1, 30'000'000'000LL)) << ReadFile(log);
  for (int k = 0; k < 30000; ++k) {
    for (const auto& p : master.Participants())
      if (p.name == "teleop" && p.next_due_ns == 0) return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ADD_FAILURE() << "teleop did not reach its first cycle\n" << ReadFile(log);
  return pid;
}

int StopAndWait(runtime::LockstepMaster& master, pid_t pid) {
  master.Stop();
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The shipped trot_forward.yaml, analytically.
double ExpectedVx(double t) {
  if (t < 3.0) return 0.0;
  if (t < 5.0) return 0.25 * (t - 3.0);
  if (t < 30.0) return 0.5;
  return 0.0;
}

TEST(TeleopProcess, LockstepScriptPublishesTheTrajectoryOnTheReferenceChannelEveryCycle) {
  const std::string stack = "tp" + std::to_string(getpid());
  ipc::UnlinkStack(stack);
  const std::string log = "/tmp/locomanip_teleop_process_" + stack + ".log";
  constexpr int64_t kPeriod = 20'000'000;  // 50 Hz
  constexpr int64_t kEnd = 32'000'000'000;
  {
    runtime::LockstepMaster master(stack, 0, 30'000'000'000LL);
    const pid_t pid = StartLockstepTeleop(
        master, stack, {"--source", "script", "--script", Source() + "/config/teleop/trot_forward.yaml"},
        log);
    const auto participants = master.Participants();
    ASSERT_EQ(participants.size(), 1u);
    EXPECT_EQ(participants[0].rank, 1);  // before the NMPC (2)

    ipc::LatestReader<ipc::Reference> reference(stack, "reference");
    ipc::Reference r{};
    int checked = 0, wrong_value = 0, wrong_stamp = 0, missing = 0, other = 0;
    uint64_t last_seq = 0;
    for (int64_t t = 0; t <= kEnd; t += kPeriod) {
      ASSERT_TRUE(master.AdvanceTo(t));
      if (!reference.Read(&r) || r.header.seq != last_seq + 1) {
        ++missing;  // not exactly one new message in this cycle
        if (reference.Read(&r)) last_seq = r.header.seq;
        continue;
      }
      last_seq = r.header.seq;
      if (r.header.stamp_ns != t) ++wrong_stamp;
      if (std::fabs(r.velocity[0] - ExpectedVx(t * 1e-9)) > 1e-9) {
        if (wrong_value++ < 5) ADD_FAILURE() << "t = " << t * 1e-9 << " s: vx " << r.velocity[0];
      }
      if (r.velocity[1] != 0.0 || r.yaw_rate != 0.0 || r.pitch != 0.0 || r.height != 0.27 ||
          r.arm_q[0] != 0.0 || r.arm_q[1] != 3.8 || r.arm_q[2] != 5.6 || r.arm_q[3] != 0.0 ||
          r.gripper != 0.0)
        ++other;
      ++checked;
    }
    EXPECT_EQ(checked, static_cast<int>(kEnd / kPeriod) + 1);
    EXPECT_EQ(missing, 0);
    EXPECT_EQ(wrong_stamp, 0);
    EXPECT_EQ(wrong_value, 0);
    EXPECT_EQ(other, 0);

    // Health: the process reports itself running with one publication per cycle.
    ipc::LatestReader<ipc::ProcessHealth> health(stack, "health.teleop");
    ipc::ProcessHealth h{};
    ASSERT_TRUE(health.Read(&h));
    EXPECT_EQ(h.state, ipc::ProcessState::kRunning);
    EXPECT_STREQ(h.counters[0].name, "published");
    EXPECT_STREQ(h.status_text, "script done: holding the last keyframe");

    // Stopping the clock ends the teleop's loop (kStopped) and the process exits cleanly.
    EXPECT_EQ(StopAndWait(master, pid), 0) << ReadFile(log);
  }
  ipc::UnlinkStack(stack);
  std::remove(log.c_str());
}

// --source remote: the test writes go2.state (as the Go2 driver does, rank 0) with the remote's bytes before
// each instant; the teleop (rank 1) turns them into the reference of the same instant. Left stick full up →
// 0.5 m/s; garbage bytes are dropped; go2.state no longer written (stale after 50 ms) → zero velocity.
TEST(TeleopProcess, LockstepRemoteFollowsGo2StateBytesAndStopsWhenTheyGoStale) {
  const std::string stack = "tr" + std::to_string(getpid());
  ipc::UnlinkStack(stack);
  const std::string log = "/tmp/locomanip_teleop_remote_" + stack + ".log";
  {
    runtime::LockstepMaster master(stack, 0, 30'000'000'000LL);
    ipc::LatestWriter<ipc::Go2State> go2(stack, "go2.state");
    const pid_t pid = StartLockstepTeleop(master, stack, {"--source", "remote"}, log);
    ipc::LatestReader<ipc::Reference> reference(stack, "reference");
    ipc::Go2State s{};
    const float up = 1.0f, nan = std::nanf("");
    ipc::Reference r{};
    std::vector<double> vx;
    for (int64_t k = 0; k <= 40; ++k) {
      const int64_t t = k * 20'000'000;
      if (k < 20) {  // 0.4 s of samples, one garbage sample among them, then nothing
        std::memcpy(s.wireless_remote + 20, k == 10 ? &nan : &up, 4);
        go2.Publish(s, t);
      }
      ASSERT_TRUE(master.AdvanceTo(t));
      ASSERT_TRUE(reference.Read(&r));
      EXPECT_EQ(r.header.stamp_ns, t);
      vx.push_back(r.velocity[0]);
    }
    for (int k = 0; k < 20; ++k)
      EXPECT_DOUBLE_EQ(vx[k], 0.5) << "cycle " << k;  // garbage at 10: last good holds
    // Last sample at 0.38 s; stale (> 50 ms) from 0.44 s on.
    for (int k = 22; k <= 40; ++k) EXPECT_EQ(vx[k], 0.0) << "cycle " << k;
    EXPECT_EQ(StopAndWait(master, pid), 0) << ReadFile(log);
  }
  ipc::UnlinkStack(stack);
  std::remove(log.c_str());
}

// --source joystick on a STAND-IN device (a FIFO fed real js_event bytes): zero velocity before the pad
// appears, the stick's command once its events arrive, zero again when the writer goes away (device lost),
// and the loss in health. The device is opened by a helper thread in wall time, so the test advances
// simulated time until the expected reference shows up (bounded), asserting the values, not when they appear.
TEST(TeleopProcess, LockstepJoystickOnStandInFifoCommandsThenStopsOnDeviceLoss) {
  const std::string stack = "tj" + std::to_string(getpid());
  ipc::UnlinkStack(stack);
  const std::string log = "/tmp/locomanip_teleop_joystick_" + stack + ".log";
  const std::string fifo = "/tmp/locomanip_teleop_fifo_" + stack;
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  {
    runtime::LockstepMaster master(stack, 0, 30'000'000'000LL);
    const pid_t pid = StartLockstepTeleop(
        master, stack, {"--source", "joystick", "--device", fifo, "--reopen-interval-ms", "10"}, log);
    ipc::LatestReader<ipc::Reference> reference(stack, "reference");
    ipc::Reference r{};
    int64_t t = 0;
    const auto advance_until = [&](auto&& done) {
      for (int k = 0; k < 20000; ++k, t += 20'000'000) {
        if (!master.AdvanceTo(t) || !reference.Read(&r)) return false;
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::microseconds(200));  // lets the helper thread open the FIFO
      }
      return false;
    };
    ASSERT_TRUE(advance_until([&] { return true; }));
    EXPECT_EQ(r.velocity[0], 0.0);  // no pad yet: zero velocity
    const int fd = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    js_event e{};
    e.type = JS_EVENT_AXIS | JS_EVENT_INIT;
    e.number = 1;  // left stick y, full up
    e.value = -32767;
    ASSERT_EQ(::write(fd, &e, sizeof(e)), static_cast<ssize_t>(sizeof(e)));
    ASSERT_TRUE(advance_until([&] { return r.velocity[0] != 0.0; })) << ReadFile(log);
    EXPECT_DOUBLE_EQ(r.velocity[0], 0.5);
    EXPECT_DOUBLE_EQ(r.height, 0.30);
    ::close(fd);  // the pad goes away
    ASSERT_TRUE(advance_until([&] { return r.velocity[0] == 0.0; })) << ReadFile(log);
    // Health (published every 100 ms of clock time) reports the loss.
    ipc::LatestReader<ipc::ProcessHealth> health(stack, "health.teleop");
    ipc::ProcessHealth h{};
    ASSERT_TRUE(advance_until([&] {
      return health.Read(&h) && std::string(h.counters[5].name) == "device_losses" &&
             h.counters[5].value == 1;
    })) << ReadFile(log);
    EXPECT_STREQ(h.status_text, "joystick lost: zero velocity, reopening");
    EXPECT_EQ(r.velocity[0], 0.0);
    EXPECT_EQ(StopAndWait(master, pid), 0) << ReadFile(log);
  }
  ::unlink(fifo.c_str());
  ipc::UnlinkStack(stack);
  std::remove(log.c_str());
}

TEST(TeleopProcess, MalformedScriptExitsWithAnErrorNamingFileLineAndKey) {
  const std::string stack = "tq" + std::to_string(getpid());
  const std::string script = "/tmp/locomanip_teleop_bad_" + stack + ".yaml";
  const std::string log = "/tmp/locomanip_teleop_bad_" + stack + ".log";
  std::ofstream(script) << "keyframes:\n  - {t: 0}\n  - {t: 2, velocity: [0.3, 0], yaw_rate: fast}\n";
  const pid_t pid = Spawn({Bin(), "--stack", stack, "--source", "script", "--script", script}, log);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  const std::string out = ReadFile(log);
  EXPECT_NE(out.find(script + ":3: keyframes[1].yaw_rate: value \"fast\" is not a number"), std::string::npos)
      << out;
  ipc::UnlinkStack(stack);
  std::remove(script.c_str());
  std::remove(log.c_str());
}

}  // namespace
}  // namespace locomanip::test
