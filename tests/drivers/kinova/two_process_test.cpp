// Claim: the master and the actuator emulator, in two real processes joined by the stand-in datagram CAN link
// (identical can_frame bytes to SocketCAN), complete the torque-mode handshake and then exchange commands and
// feedback at 500 Hz with no sequence gaps; after the commands stop, the emulator's 200 ms watchdog has put
// every joint into safe hold. Only statistics with generous bounds are asserted: the VM has millisecond
// hiccups (platform.md), so no deadline is.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include "drivers/kinova/arm_master.hpp"
#include "drivers/kinova/codec.hpp"
#include "drivers/kinova/datagram_transport.hpp"

#ifndef LOCOMANIP_KINOVA_EMULATOR_PROCESS
#error "LOCOMANIP_KINOVA_EMULATOR_PROCESS must name the helper executable"
#endif

namespace locomanip::kinova {
namespace {

int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntil(int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Reads from `fd` until `needle` appears or `timeout_ms` passes.
bool ReadUntil(int fd, const std::string& needle, int timeout_ms, std::string* out) {
  const int64_t deadline = NowNs() + int64_t{timeout_ms} * 1'000'000;
  char buf[4096];
  while (out->find(needle) == std::string::npos) {
    const int64_t left_ms = (deadline - NowNs()) / 1'000'000;
    if (left_ms <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left_ms)) <= 0) continue;
    const ssize_t n = read(fd, buf, sizeof(buf));
    if (n <= 0) return out->find(needle) != std::string::npos;
    out->append(buf, static_cast<std::size_t>(n));
  }
  return true;
}

std::map<std::string, double> ParseStats(const std::string& text) {
  std::map<std::string, double> stats;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) stats[line.substr(0, eq)] = std::stod(line.substr(eq + 1));
  }
  return stats;
}

// Drain the link into a batch without waiting.
void Drain(DatagramCanTransport& link, FrameBatch* rx) {
  rx->Clear();
  can_frame f;
  while (rx->count < FrameBatch::kCapacity) {
    const TransportStatus s = link.Receive(&f, std::chrono::nanoseconds(0));
    if (s == TransportStatus::kNoFrame || s == TransportStatus::kError) break;
    if (s == TransportStatus::kOk) rx->Push(f);
  }
}

TEST(KinovaTwoProcess,
     StandInDatagramTransport_HandshakeAnd500HzExchangeBetweenTwoProcessesThenEmulatorWatchdog) {
  const std::string name = "twoproc-" + std::to_string(getpid());
  const std::string dir = "/tmp";
  DatagramCanTransport link =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster, dir));

  int out_pipe[2];
  ASSERT_EQ(pipe2(out_pipe, O_CLOEXEC), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    execl(LOCOMANIP_KINOVA_EMULATOR_PROCESS, LOCOMANIP_KINOVA_EMULATOR_PROCESS, name.c_str(), dir.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out_pipe[1]);
  std::string child_out;
  struct ChildReaper {  // never leave the helper running, whatever assertion fails
    pid_t pid;
    ~ChildReaper() {
      if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
  } reaper{child};
  ASSERT_TRUE(ReadUntil(out_pipe[0], "ready\n", 10'000, &child_out)) << "helper did not start: " << child_out;

  ArmCanMaster master;
  ArmInput input;
  input.finger_target = {0.7, 0.7, 0.7};
  FrameBatch rx, tx;
  constexpr int64_t kPeriod = 2'000'000;
  constexpr int kCycles = 1500;  // 3 s of 500 Hz after the handshake
  int64_t t = NowNs();
  const int64_t t_start = t;
  master.Start(t);
  int cycles_to_running = -1, running_cycles = 0;
  uint64_t commands_at_running = 0;
  for (int cycle = 0; running_cycles < kCycles && cycle < 5000; ++cycle) {
    t += kPeriod;
    SleepUntil(t);
    const int64_t now = NowNs();
    Drain(link, &rx);
    input.stamp_ns = now;
    for (int j = 0; j < kNumJoints; ++j)
      input.tau[static_cast<std::size_t>(j)] = 0.3 * std::sin(2.0 * M_PI * (now - t_start) * 1e-9 + j);
    const MasterPhase phase = master.Step(now, input, rx.view(), &tx);
    if (phase == MasterPhase::kRunning) {
      if (cycles_to_running < 0) {
        cycles_to_running = cycle;
        commands_at_running = master.counters().commands_sent;
      }
      ++running_cycles;
    }
    ASSERT_NE(phase, MasterPhase::kFailed) << "handshake failed";
    for (const can_frame& f : tx.view()) (void)link.Send(f);
  }
  const int64_t t_end = NowNs();
  ASSERT_GE(cycles_to_running, 0) << "never reached kRunning";

  // Stop commanding for 300 ms (> the 200 ms actuator watchdog), then ask each joint for its feedback.
  const int64_t silent_from = NowNs();
  while (NowNs() - silent_from < 300'000'000) {
    Drain(link, &rx);
    SleepUntil(NowNs() + kPeriod);
  }
  Drain(link, &rx);
  for (uint8_t a : kJointAddress) {
    can_frame f;
    ASSERT_EQ(EncodeGetFeedback(a, &f), CodecStatus::kOk);
    ASSERT_EQ(link.Send(f), TransportStatus::kOk);
  }
  int safe_hold = 0, replies = 0;
  const int64_t wait_until = NowNs() + 2'000'000'000;
  while (replies < kNumJoints && NowNs() < wait_until) {
    can_frame f;
    if (link.Receive(&f, std::chrono::milliseconds(50)) != TransportStatus::kOk) continue;
    Message m;
    if (Decode(f, Receiver::kMaster, &m) != CodecStatus::kOk || m.function != Function::kJointFeedback)
      continue;
    ++replies;
    if (m.joint_feedback.mode == JointMode::kSafeHold) ++safe_hold;
  }

  ASSERT_EQ(kill(child, SIGTERM), 0);
  ReadUntil(out_pipe[0], "finger0_target=", 10'000, &child_out);
  ReadUntil(out_pipe[0], "\n@@eof", 2'000, &child_out);  // read to EOF
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  reaper.pid = -1;
  close(out_pipe[0]);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << child_out;
  const auto emu = ParseStats(child_out);

  const MasterCounters& c = master.counters();
  const double seconds = (t_end - t_start) * 1e-9;
  const uint64_t run_commands = c.commands_sent - commands_at_running;
  std::printf(
      "[ stats    ] handshake %d cycles; %.2f s; commands %llu (%.0f/s per joint); on time %llu, late %llu, "
      "missing at next cycle %llu; emulator received %.0f, seq gaps %.0f, sent feedback %.0f\n",
      cycles_to_running, seconds, static_cast<unsigned long long>(c.commands_sent),
      run_commands / 4.0 / (running_cycles * kPeriod * 1e-9),
      static_cast<unsigned long long>(c.feedback_on_time), static_cast<unsigned long long>(c.feedback_late),
      static_cast<unsigned long long>(c.feedback_missing), emu.at("commands_received"), emu.at("seq_gaps"),
      emu.at("feedback_sent"));

  // Handshake: every joint entered torque mode (again, if a long hiccup made the master re-enter a joint).
  EXPECT_GE(emu.at("mode_switch_accepted"), 4.0);
  EXPECT_LT(cycles_to_running, 500);
  // Exchange: one command per joint per cycle, all of them delivered, in sequence.
  // (A hiccup longer than the actuators' 200 ms watchdog makes the master re-enter a joint: its handshake frames
  // are commands too.)
  if (c.actuator_dropouts == 0) {
    EXPECT_EQ(run_commands, 4u * (kCycles - 1));
  }
  EXPECT_GE(run_commands, 4u * (kCycles - 1));
  EXPECT_EQ(emu.at("commands_received"), static_cast<double>(c.commands_sent));
  EXPECT_EQ(emu.at("seq_gaps"), 0.0);
  EXPECT_EQ(emu.at("frames_rejected"), 0.0);
  EXPECT_EQ(emu.at("send_failures"), 0.0);
  EXPECT_EQ(c.frames_rejected, 0u);
  // Feedback: every command is answered by its own frame (request/reply), and the emulator answered every
  // command it received. Whether an answer makes it by the next 2 ms cycle depends on the scheduler (either
  // process may be descheduled for milliseconds under load, platform.md), so the on-time/late split is a
  // printed statistic, not an assertion: after a hiccup several answers arrive in one drain, and the per-cycle
  // classification of the older ones is schedule-dependent by design.
  uint64_t feedback_frames = 0;
  for (int j = 0; j < kNumJoints; ++j) feedback_frames += master.joint(j).feedback_count;
  EXPECT_GE(feedback_frames + 4 * 8, c.commands_sent);  // the last few cycles' answers arrive after the loop
  EXPECT_GE(emu.at("feedback_sent"), emu.at("commands_received"));
  EXPECT_GT(c.feedback_on_time, 0u);  // the echo matching works at all
  // Rate: 500 Hz nominal; assert only that the loop ran at a few hundred Hz on average.
  EXPECT_GT(running_cycles / (seconds > 0 ? seconds : 1.0), 250.0);
  EXPECT_NEAR(emu.at("finger0_target"), 0.7, 1e-3);
  EXPECT_GT(emu.at("finger_commands"), 0.0);
  // After 300 ms without commands every joint is in safe hold.
  EXPECT_EQ(replies, kNumJoints);
  EXPECT_EQ(safe_hold, kNumJoints);
  EXPECT_EQ(emu.at("watchdog_trips"), 4.0);
}

}  // namespace
}  // namespace locomanip::kinova
