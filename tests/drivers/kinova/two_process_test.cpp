// Claim: the master and the actuator emulator, in two real processes joined by the stand-in datagram CAN link
// (identical can_frame bytes to SocketCAN), complete the torque-mode handshake and then exchange commands and
// feedback with nothing lost and nothing out of sequence in either direction; after the commands stop, the
// emulator's command watchdog puts every joint into safe hold.
//
// Only what the protocol and the link guarantee under any scheduling is asserted (tests/README.md: behaviour,
// never timing). Either process may be descheduled for hundreds of milliseconds on a loaded machine
// (platform.md), so:
//   - the link is made lossless by construction: the test's sends wait for room in the socket instead of
//     dropping (back-pressure), and the master's send buffer is a quarter of the emulator's, so the
//     emulator's replies (one per frame received) can never fill its own buffer; then every count is exact;
//   - every deadline only bounds a hang (the handshake's retry budget, the wait for safe hold);
//   - what depends on timing is counted and printed, not asserted: the cycle rate, how many cycles the
//     handshake took, the on-time/late split of the feedback, re-entries after a stall longer than the 200 ms
//     watchdog. Their exact values on a deterministic schedule are
//     tests/drivers/kinova/protocol_sim_test.cpp's.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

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

// The test's side of the link: sends that wait for room instead of dropping, and every frame received, so
// that nothing the emulator sends goes uncounted.
class ReliableEnd {
 public:
  explicit ReliableEnd(DatagramCanTransport& link) : link_(link) {}

  // Sends `f`, waiting (poll POLLOUT) while the socket's send buffer is full. A hang bound only: false after
  // 10 s.
  bool Send(const can_frame& f) {
    const int64_t give_up = NowNs() + 10'000'000'000;
    for (;;) {
      const TransportStatus s = link_.Send(f);
      if (s == TransportStatus::kOk) return true;
      if (s != TransportStatus::kWouldBlock || NowNs() > give_up) {
        ++send_failures;
        return false;
      }
      ++send_waits;
      pollfd p{link_.fd(), POLLOUT, 0};
      poll(&p, 1, 100);
    }
  }

  // Everything queued now (without waiting), in arrival order.
  const std::vector<can_frame>& DrainAll() {
    rx_.clear();
    can_frame f;
    for (;;) {
      const TransportStatus s = link_.Receive(&f, std::chrono::nanoseconds(0));
      if (s == TransportStatus::kOk) {
        rx_.push_back(f);
      } else if (s != TransportStatus::kMalformed) {
        break;
      }
    }
    return rx_;
  }

  uint64_t send_waits = 0, send_failures = 0;

 private:
  DatagramCanTransport& link_;
  std::vector<can_frame> rx_;
};

// Feedback frames the test read itself (outside ArmCanMaster::Step), and each joint's mode in the newest one.
struct FeedbackTally {
  uint64_t joint = 0, finger = 0;
  std::array<JointMode, kNumJoints> last_mode{};
  void Count(const std::vector<can_frame>& frames) {
    for (const can_frame& f : frames) {
      Message m;
      if (Decode(f, Receiver::kMaster, &m) != CodecStatus::kOk) continue;
      if (m.function == Function::kJointFeedback) {
        ++joint;
        last_mode[static_cast<std::size_t>(JointIndex(m.address))] = m.joint_feedback.mode;
      } else if (m.function == Function::kFingerFeedback) {
        ++finger;
      }
    }
  }
};

// The emulator answers every frame it receives with at most one frame, so the replies it has in flight are
// at most the master's frames in flight plus one cycle's worth: with the master's send buffer a quarter of
// the emulator's (same 16-byte datagrams), the emulator's sends can never find its buffer full.
void QuarterTheSendBuffer(int fd) {
  int default_sndbuf = 0, sndbuf = 0;
  socklen_t len = sizeof(int);
  ASSERT_EQ(getsockopt(fd, SOL_SOCKET, SO_SNDBUF, &default_sndbuf, &len), 0);
  const int request = default_sndbuf / 8;  // the kernel doubles the value set
  ASSERT_EQ(setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &request, sizeof(request)), 0);
  len = sizeof(int);
  ASSERT_EQ(getsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, &len), 0);
  ASSERT_LE(sndbuf, default_sndbuf / 2) << "the master's send buffer must stay well below the emulator's";
}

// The helper process (the actuator emulator on the other end of the link), its stdout read through a pipe.
// Never left running, whatever assertion fails.
struct EmulatorProcess {
  pid_t pid = -1;
  int out_fd = -1;
  std::string out;
  ~EmulatorProcess() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    if (out_fd >= 0) close(out_fd);
  }
};

// Starts the emulator on link `name` in `dir` and waits for its "ready".
void StartEmulator(const std::string& name, const std::string& dir, EmulatorProcess* emu) {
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
  emu->pid = child;
  emu->out_fd = out_pipe[0];
  ASSERT_TRUE(ReadUntil(emu->out_fd, "ready\n", 30'000, &emu->out)) << "helper did not start: " << emu->out;
}

// Stops the emulator (SIGTERM: it prints its counters and exits 0) and parses its counters.
void StopEmulator(EmulatorProcess* emu, std::map<std::string, double>* stats) {
  ASSERT_EQ(kill(emu->pid, SIGTERM), 0);
  ReadUntil(emu->out_fd, "finger0_target=", 30'000, &emu->out);
  ReadUntil(emu->out_fd, "\n@@eof", 2'000, &emu->out);  // read to EOF
  int status = 0;
  ASSERT_EQ(waitpid(emu->pid, &status, 0), emu->pid);
  emu->pid = -1;
  close(emu->out_fd);
  emu->out_fd = -1;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << emu->out;
  *stats = ParseStats(emu->out);
}

// The master's cycles: counts of the handshake and of the running exchange.
struct Exchange {
  int64_t t_start = 0, t_end = 0;
  int cycles = 0, cycles_to_running = -1, running_cycles = 0, cycles_after_running = 0;
  uint64_t skipped_periods = 0, commands_at_running = 0;
};

constexpr int kRunningCycles = 1500;  // 3 s of 500 Hz once running

// The master at 500 Hz against the emulator: the handshake, then kRunningCycles cycles of torque commands
// (sines). The retry budget of the handshake (20 resends 10 ms apart) is a wall-clock bound, right for the
// robot and tested on a deterministic schedule in protocol_sim_test; here the budget only bounds a hang.
void RunExchange(ArmCanMaster& master, ReliableEnd& end, Exchange* x) {
  ArmInput input;
  input.finger_target = {0.7, 0.7, 0.7};
  FrameBatch tx;
  constexpr int64_t kPeriod = 2'000'000;
  x->t_start = NowNs();
  const int64_t give_up = x->t_start + 120'000'000'000;  // a hang bound, not a timing claim
  int64_t due = x->t_start;
  master.Start(x->t_start);
  while (x->running_cycles < kRunningCycles && NowNs() < give_up) {
    // Phase-keeping like runtime::PeriodicLoop: a late wake-up skips the missed periods instead of bursting.
    due += kPeriod;
    if (NowNs() > due) {
      const int64_t missed = (NowNs() - due) / kPeriod + 1;
      x->skipped_periods += static_cast<uint64_t>(missed);
      due += missed * kPeriod;
    }
    SleepUntil(due);
    const int64_t now = NowNs();
    const std::vector<can_frame>& rx = end.DrainAll();
    input.stamp_ns = now;
    for (int j = 0; j < kNumJoints; ++j)
      input.tau[static_cast<std::size_t>(j)] = 0.3 * std::sin(2.0 * M_PI * (now - x->t_start) * 1e-9 + j);
    const MasterPhase phase = master.Step(now, input, rx, &tx);
    ++x->cycles;
    ASSERT_NE(phase, MasterPhase::kFailed) << "handshake failed";
    ASSERT_NE(phase, MasterPhase::kFault) << "an actuator faulted";
    if (x->cycles_to_running >= 0) ++x->cycles_after_running;
    if (phase == MasterPhase::kRunning) {
      if (x->cycles_to_running < 0) {
        x->cycles_to_running = x->cycles;
        x->commands_at_running = master.counters().commands_sent;
      }
      ++x->running_cycles;
    }
    for (const can_frame& f : tx.view()) ASSERT_TRUE(end.Send(f)) << "the link is lost";
  }
  x->t_end = NowNs();
}

// Stop commanding and ask each joint for its feedback, round after round, until every joint answers that it
// is in safe hold. The watchdog counts 200 ms from when the emulator *processed* the last command, which a
// stalled emulator does late, so no fixed silence is assumed: the rounds repeat until the outcome (a hang
// bound of 30 s). Each round ends with a get-feedback to finger 0: its reply is a finger feedback frame,
// the (finger commands + k)-th one for round k (every finger command is answered by exactly one, in order
// on the link), so the joint frames before it are this round's answers (or older ones).
void AwaitSafeHold(const ArmCanMaster& master, ReliableEnd& end, FeedbackTally* outside, int* rounds,
                   bool* all_safe_hold) {
  SleepUntil(NowNs() + 250'000'000);
  const uint64_t finger_replies_to_commands = master.counters().finger_commands_sent;
  const int64_t hold_give_up = NowNs() + 30'000'000'000;
  while (!*all_safe_hold && NowNs() < hold_give_up) {
    ++*rounds;
    for (uint8_t a : kJointAddress) {
      can_frame f;
      ASSERT_EQ(EncodeGetFeedback(a, &f), CodecStatus::kOk);
      ASSERT_TRUE(end.Send(f));
    }
    can_frame marker;
    ASSERT_EQ(EncodeGetFeedback(kFingerAddress[0], &marker), CodecStatus::kOk);
    ASSERT_TRUE(end.Send(marker));
    const uint64_t round_done = finger_replies_to_commands + static_cast<uint64_t>(*rounds);
    while (master.counters().finger_feedback + outside->finger < round_done && NowNs() < hold_give_up) {
      outside->Count(end.DrainAll());
      SleepUntil(NowNs() + 5'000'000);
    }
    *all_safe_hold = true;
    for (JointMode m : outside->last_mode) *all_safe_hold = *all_safe_hold && m == JointMode::kSafeHold;
    if (!*all_safe_hold) SleepUntil(NowNs() + 50'000'000);
  }
}

// What depends on timing: printed and recorded as properties, never a pass criterion.
void ReportTiming(const Exchange& x, const MasterCounters& c, const ReliableEnd& end,
                  const std::map<std::string, double>& emu, int rounds) {
  const double seconds = (x.t_end - x.t_start) * 1e-9;
  const double rate = x.cycles / (seconds > 0 ? seconds : 1.0);
  std::printf(
      "[ stats    ] handshake %d cycles; %d cycles in %.2f s (%.0f Hz), %llu periods skipped; commands %llu; "
      "on time %llu, late %llu, missing at next cycle %llu; feedback timeouts %llu, actuator dropouts %llu; "
      "send waits %llu; emulator received %.0f, seq gaps %.0f, sent feedback %.0f, watchdog trips %.0f; "
      "safe hold after %d round(s)\n",
      x.cycles_to_running, x.cycles, seconds, rate, static_cast<unsigned long long>(x.skipped_periods),
      static_cast<unsigned long long>(c.commands_sent), static_cast<unsigned long long>(c.feedback_on_time),
      static_cast<unsigned long long>(c.feedback_late), static_cast<unsigned long long>(c.feedback_missing),
      static_cast<unsigned long long>(c.feedback_timeouts),
      static_cast<unsigned long long>(c.actuator_dropouts), static_cast<unsigned long long>(end.send_waits),
      emu.at("commands_received"), emu.at("seq_gaps"), emu.at("feedback_sent"), emu.at("watchdog_trips"),
      rounds);
  ::testing::Test::RecordProperty("cycle_rate_hz", std::to_string(rate));
  ::testing::Test::RecordProperty("handshake_cycles", std::to_string(x.cycles_to_running));
  ::testing::Test::RecordProperty("feedback_on_time", std::to_string(c.feedback_on_time));
}

TEST(KinovaTwoProcess,
     StandInDatagramTransport_HandshakeAndLosslessExchangeBetweenTwoProcessesThenEmulatorWatchdog) {
  const std::string name = "twoproc-" + std::to_string(getpid());
  const std::string dir = "/tmp";
  DatagramCanTransport link =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster, dir));
  ASSERT_NO_FATAL_FAILURE(QuarterTheSendBuffer(link.fd()));
  ReliableEnd end(link);
  EmulatorProcess emulator;
  ASSERT_NO_FATAL_FAILURE(StartEmulator(name, dir, &emulator));

  ArmCanMasterConfig config;
  config.max_retries = 6000;  // the handshake's retry budget bounds a hang only (60 s): see RunExchange
  ArmCanMaster master(config);
  Exchange x;
  ASSERT_NO_FATAL_FAILURE(RunExchange(master, end, &x));
  ASSERT_GE(x.cycles_to_running, 0) << "never reached kRunning";
  ASSERT_EQ(x.running_cycles, kRunningCycles) << "the exchange did not complete within the hang bound";
  FeedbackTally outside;  // feedback frames read after the master's last Step
  int rounds = 0;
  bool all_safe_hold = false;
  ASSERT_NO_FATAL_FAILURE(AwaitSafeHold(master, end, &outside, &rounds, &all_safe_hold));
  std::map<std::string, double> emu;
  ASSERT_NO_FATAL_FAILURE(StopEmulator(&emulator, &emu));
  outside.Count(end.DrainAll());  // whatever the emulator sent last (its datagrams outlive it in our queue)

  const MasterCounters& c = master.counters();
  const uint64_t run_commands = c.commands_sent - x.commands_at_running;
  uint64_t step_joint_feedback = 0;
  for (int j = 0; j < kNumJoints; ++j) step_joint_feedback += master.joint(j).feedback_count;
  ReportTiming(x, c, end, emu, rounds);

  // Handshake: every joint entered torque mode (again, after a stall beyond the watchdog made the master
  // re-enter it).
  EXPECT_GE(emu.at("mode_switch_accepted"), 4.0);
  // Exchange: from the first running cycle on, every joint is in kTorque or re-entering (kSwitch) — no fault,
  // no failure (asserted above) — and each such joint gets exactly one command per Step: exactly 4 per cycle,
  // whatever the schedule.
  EXPECT_EQ(run_commands, 4u * static_cast<uint64_t>(x.cycles_after_running));
  // Lossless and in sequence in the master → emulator direction: every frame was sent (back-pressure, no
  // drop).
  EXPECT_EQ(end.send_failures, 0u);
  EXPECT_EQ(emu.at("commands_received"), static_cast<double>(c.commands_sent));
  EXPECT_EQ(emu.at("seq_gaps"), 0.0);
  EXPECT_EQ(emu.at("seq_repeats"), 0.0);
  EXPECT_EQ(emu.at("frames_rejected"), 0.0);
  EXPECT_EQ(emu.at("receive_malformed"), 0.0);
  EXPECT_EQ(c.frames_rejected, 0u);
  EXPECT_EQ(link.counters().receive_malformed, 0u);
  // Lossless in the emulator → master direction: its sends never failed (buffer sizing above), and every
  // feedback frame it sent was read, by the master's Steps or after them.
  EXPECT_EQ(emu.at("send_failures"), 0.0);
  EXPECT_EQ(static_cast<double>(step_joint_feedback + c.finger_feedback + outside.joint + outside.finger),
            emu.at("feedback_sent"));
  // Request/reply: every command and every finger command is answered by its own feedback frame.
  EXPECT_GE(emu.at("feedback_sent"), emu.at("commands_received") + emu.at("finger_commands"));
  // The master classifies each command once, at the next Step: answered on time or missing (a later answer
  // is counted late); only the last Step's commands (at most 4) are still outstanding.
  EXPECT_LE(c.feedback_on_time + c.feedback_missing, c.commands_sent);
  EXPECT_GE(c.feedback_on_time + c.feedback_missing + 4, c.commands_sent);
  EXPECT_NEAR(emu.at("finger0_target"), 0.7, 1e-3);
  EXPECT_GT(emu.at("finger_commands"), 0.0);
  EXPECT_EQ(emu.at("finger_commands"), static_cast<double>(c.finger_commands_sent));
  // After the commands stopped, every joint reports safe hold, which only the watchdog enters: each joint
  // tripped at least once, and at most once per entry into torque mode. Without a re-entry (no dropout, no
  // feedback timeout) each joint entered torque mode exactly once, so exactly 4 trips.
  EXPECT_TRUE(all_safe_hold) << "joint modes " << static_cast<int>(outside.last_mode[0]) << " "
                             << static_cast<int>(outside.last_mode[1]) << " "
                             << static_cast<int>(outside.last_mode[2]) << " "
                             << static_cast<int>(outside.last_mode[3]) << " after " << rounds << " rounds";
  EXPECT_GE(emu.at("watchdog_trips"), 4.0);
  EXPECT_LE(emu.at("watchdog_trips"), emu.at("mode_switch_accepted"));
  if (c.actuator_dropouts == 0 && c.feedback_timeouts == 0) {
    EXPECT_EQ(emu.at("watchdog_trips"), 4.0);
  }
}

}  // namespace
}  // namespace locomanip::kinova
