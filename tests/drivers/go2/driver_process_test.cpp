// The Go2 driver process as the robot would see it, against a test that plays both the robot (rt/lowstate
// over real Cyclone DDS on loopback, reading rt/lowcmd) and the stack (supervisor.status, go2.command in
// shared memory). Claims: fresh, armed commands pass through (clamped); a stale command and a stack that is
// not armed both give the driver's own damping (kp = 0, kd > 0) whatever the controller writes; the robot
// state arrives on go2.state; every sample the driver sends carries a valid CRC.
//
// Only what the output gate guarantees under any scheduling is asserted (tests/README.md): the test's threads
// and the driver may each be descheduled for hundreds of ms on a loaded machine (platform.md), and the gate
// is right to damp when that makes a command older than its 20 ms timeout. So every command carries its
// sequence number (in dq, which the gate passes through unchanged) and the test records when it published
// each one; a LowCmd then says which command it passed, and the claims become ones about causality, not about
// a window of wall time:
//   - armed and fresh: every damping between two passed commands is explained by a gap of more than the
//     timeout in the command (or status) stream around it, never spurious;
//   - command stops: the last command passes at most timeout / period + 1 times, then only damping;
//   - not armed: commands published once the driver has reported "not-armed" never pass.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "dds_domain.hpp"
#include "drivers/go2/crc.hpp"
#include "drivers/go2/dds_link.hpp"
#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/segment.hpp"

namespace locomanip::go2 {
namespace {

using namespace std::chrono_literals;

constexpr int64_t kCommandTimeoutNs = 20'000'000;  // --command-timeout-ms 20
constexpr int64_t kDriverPeriodNs = 2'000'000;     // the driver's 500 Hz
// On the wall clock the driver's cycles follow LowState arrival, at least 0.75 period apart (--min-spacing).
constexpr int64_t kDriverMinSpacingNs = kDriverPeriodNs * 3 / 4;
constexpr float kPhase3Q = 0.7f;                   // q of the commands published while not armed

// One LowCmd the driver sent, as the robot received it.
struct Sent {
  enum Kind { kActive, kDamping, kOther } kind;
  uint32_t seq;  // the passed command's sequence number (kActive)
  float q;
  int phase;  // the test phase when it was received
};

// Never leaves a child running, whatever assertion returns early.
struct Reaper {
  pid_t pid;
  ~Reaper() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// The driver under test on the wall clock with a 20 ms command timeout and damping kd 2.5.
pid_t SpawnDriver(const std::string& stack, int domain) {
  const pid_t driver = fork();
  if (driver == 0) {
    const std::string bin = std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-go2-driver";
    const std::string dom = std::to_string(domain);
    execl(bin.c_str(), bin.c_str(), "--stack", stack.c_str(), "--domain", dom.c_str(), "--clock", "wall",
          "--command-timeout-ms", "20", "--damping-kd", "2.5", nullptr);
    _exit(127);
  }
  return driver;
}

// The robot (rt/lowstate) and the stack (supervisor.status, go2.command) at 500 Hz from a thread of their
// own, in the test phase set: 0 armed + fresh commands, 1 commands stop, 2 not armed (no commands), 3 not
// armed + fresh commands (q = kPhase3Q). Each command carries its sequence number in dq, and the time it was
// published is kept (published_ns) for the causal claims.
class RobotAndStack {
 public:
  static constexpr uint32_t kMaxSeq = 1 << 18;

  RobotAndStack(LowStateWriter& lowstate, ipc::LatestWriter<ipc::SupervisorStatus>& status,
                ipc::LatestWriter<ipc::Go2Command>& command)
      : lowstate_(lowstate), status_(status), command_(command), published_ns_(kMaxSeq, 0) {
    thread_ = std::thread([this] { Run(); });
  }
  ~RobotAndStack() { Stop(); }

  int phase() const { return phase_.load(); }
  // Sets the phase and waits until the thread has published in it.
  void EnterPhase(int p) {
    phase_ = p;
    while (phase_seen_.load() != p) std::this_thread::sleep_for(1ms);
  }
  void SetPhase(int p) { phase_ = p; }
  int64_t last_seq() const { return last_seq_.load(std::memory_order_acquire); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // After Stop().
  const std::vector<int64_t>& published_ns() const { return published_ns_; }

 private:
  void Run() {
    LowStateImage img{};
    uint32_t tick = 0, seq = 0;
    while (!stop_) {
      const int p = phase_.load();  // one read per iteration: status and command of the same phase
      img.tick = tick++;
      for (int i = 0; i < 12; ++i) img.motor_state[i].q = 0.1f * static_cast<float>(i);
      lowstate_.Write(img);
      ipc::SupervisorStatus s{};
      s.mode = p >= 2 ? ipc::SafetyMode::kDamping : ipc::SafetyMode::kRunning;
      status_.Publish(s, runtime::MonotonicNowNs());
      if ((p == 0 || p == 3) && seq < kMaxSeq) {
        ipc::Go2Command c{};
        c.mode = ipc::LegCommandMode::kActive;
        for (int i = 0; i < 12; ++i) {
          c.q[i] = p == 3 ? kPhase3Q : 0.5f;
          c.dq[i] = static_cast<float>(seq);  // exact in a float below 2^24
          c.kp[i] = 33.f;
          c.kd[i] = 1.5f;
          c.tau[i] = 100.f;  // beyond every motor's limit: must be clamped
        }
        const int64_t t = runtime::MonotonicNowNs();
        published_ns_[seq] = t;  // written before last_seq_
        command_.Publish(c, t);
        last_seq_.store(seq++, std::memory_order_release);
      }
      phase_seen_.store(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  LowStateWriter& lowstate_;
  ipc::LatestWriter<ipc::SupervisorStatus>& status_;
  ipc::LatestWriter<ipc::Go2Command>& command_;
  std::atomic<int> phase_{0}, phase_seen_{-1};
  std::atomic<bool> stop_{false};
  std::vector<int64_t> published_ns_;
  std::atomic<int64_t> last_seq_{-1};
  std::thread thread_;
};

// Every LowCmd received, classified: the controller's command (kp 33, kd 1.5: its seq from dq), the driver's
// damping (kp 0, kd 2.5, tau 0), or anything else.
class LowCmdLog {
 public:
  LowCmdLog(LowCmdReader& lowcmd, const RobotAndStack& robot) : lowcmd_(lowcmd), robot_(robot) {
    sent_.reserve(1 << 16);
  }

  // Takes LowCmds until `done()` holds; false if it did not within the deadline (a hang bound, not a timing
  // claim).
  template <class Done>
  bool Collect(const Done& done, std::chrono::seconds deadline) {
    const auto give_up = std::chrono::steady_clock::now() + deadline;
    while (!done()) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      if (!lowcmd_.WaitForData(50ms)) continue;
      lowcmd_.TakeEach([&](const LowCmdImage& cmd) {
        const MotorCmdImage& m = cmd.motor_cmd[0];
        Sent e{Sent::kOther, 0, m.q, robot_.phase()};
        if (m.kp == 33.f && m.kd == 1.5f) {
          e.kind = Sent::kActive;
          e.seq = static_cast<uint32_t>(m.dq);
          max_tau_ = std::max(max_tau_, cmd.motor_cmd[2].tau);
        } else if (m.kp == 0.f && m.kd == 2.5f && m.tau == 0.f) {
          e.kind = Sent::kDamping;
        }
        sent_.push_back(e);
      });
    }
    return true;
  }
  long Count(Sent::Kind kind, int in_phase) const {
    return static_cast<long>(std::count_if(
        sent_.begin(), sent_.end(), [&](const Sent& e) { return e.kind == kind && e.phase == in_phase; }));
  }
  const std::vector<Sent>& sent() const { return sent_; }
  float max_tau() const { return max_tau_; }  // of the calf (motor 2) in passed commands

 private:
  LowCmdReader& lowcmd_;
  const RobotAndStack& robot_;
  std::vector<Sent> sent_;
  float max_tau_ = 0;
};

// Phase 2: the driver's health says "not-armed" (meanwhile the LowCmds keep being taken). False after 60 s.
bool WaitForNotArmed(ipc::LatestReader<ipc::ProcessHealth>& driver_health, LowCmdLog& log) {
  bool driver_saw_not_armed = false;
  for (const auto give_up = std::chrono::steady_clock::now() + 60s;
       !driver_saw_not_armed && std::chrono::steady_clock::now() < give_up;) {
    ipc::ProcessHealth h{};
    driver_saw_not_armed = driver_health.Read(&h) && std::string(h.status_text) == "not-armed";
    bool once = false;  // meanwhile, one round of taking what the driver sends
    if (!driver_saw_not_armed) log.Collect([&] { return std::exchange(once, true); }, 10s);
  }
  return driver_saw_not_armed;
}

// The dampings of the armed-and-fresh phase (sent[0, end)), judged against the publication times.
struct ArmedFreshDampings {
  int unexplained = 0, explained = 0, before_first = 0;
  bool actives_in_order = true;
};

// A damping between passed commands a and b (in the order sent, which reliable DDS keeps) comes from a cycle
// that found the command or the status stale. Stale command: the cycle read seq s with a <= s < b, and
// nothing was published for more than the timeout after s. Stale status: no status for 200 ms, so a command
// gap of more than 100 ms next to a status read between a and b. Either way some gap between consecutive
// publications of seqs a-1 .. b+2 exceeds the command timeout.
ArmedFreshDampings JudgeArmedFreshDampings(const std::vector<Sent>& sent, std::size_t end,
                                           const std::vector<int64_t>& published_ns, int64_t last_fresh) {
  auto max_gap_ns = [&](int64_t from, int64_t to) {
    int64_t gap = 0;
    for (int64_t s = std::max<int64_t>(from, 0); s < std::min<int64_t>(to, last_fresh); ++s)
      gap = std::max(
          gap, published_ns[static_cast<std::size_t>(s + 1)] - published_ns[static_cast<std::size_t>(s)]);
    return gap;
  };
  ArmedFreshDampings r;
  int64_t prev_active = -1;
  for (std::size_t i = 0; i < end; ++i) {
    if (sent[i].kind == Sent::kActive) {
      r.actives_in_order = r.actives_in_order && static_cast<int64_t>(sent[i].seq) >= prev_active;
      prev_active = sent[i].seq;
      continue;
    }
    if (sent[i].kind != Sent::kDamping) continue;
    if (prev_active < 0) {  // before the first command reached the driver (start-up, discovery)
      ++r.before_first;
      continue;
    }
    std::size_t next = i + 1;
    while (next < end && sent[next].kind != Sent::kActive) ++next;
    if (next == end) continue;  // after the last passed command: judged with phase 1
    if (max_gap_ns(prev_active - 1, static_cast<int64_t>(sent[next].seq) + 2) > kCommandTimeoutNs) {
      ++r.explained;
    } else {
      ++r.unexplained;
    }
  }
  return r;
}

TEST(Go2DriverProcess, PassesArmedFreshCommandsAndDampsOnStaleCommandsOrWhenNotArmed) {
  const std::string stack = "go2drv" + std::to_string(getpid());
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  ipc::UnlinkStack(stack);
  ipc::LatestWriter<ipc::SupervisorStatus> status(stack, "supervisor.status");
  ipc::LatestWriter<ipc::Go2Command> command(stack, "go2.command");
  ipc::LatestReader<ipc::Go2State> state(stack, "go2.state");
  ipc::LatestReader<ipc::ProcessHealth> driver_health(stack, "health.go2-driver");

  Go2DdsConfig dds;
  dds.domain_id = static_cast<uint32_t>(domain);
  Go2DdsParticipant participant(dds);
  LowStateWriter lowstate(participant);
  ReaderOptions ropt = DefaultReaderOptions<LowCmdImage>();
  ropt.reliability = Reliability::kReliable;  // in order; nothing assumed about how many arrive
  ropt.history_depth = 256;
  LowCmdReader lowcmd(participant, ropt);

  const pid_t driver = SpawnDriver(stack, domain);
  Reaper reaper{driver};
  RobotAndStack robot(lowstate, status, command);  // phase 0
  LowCmdLog log(lowcmd, robot);

  // 0. Armed and fresh: 250 passed commands (DDS discovery included in the deadline).
  ASSERT_TRUE(log.Collect([&] { return log.Count(Sent::kActive, 0) >= 250; }, 60s))
      << "commands never passed";
  const std::size_t phase0_end = log.sent().size();
  // 1. The command stops. The last command is the last one published before the robot thread saw phase 1.
  robot.EnterPhase(1);
  const int64_t last_fresh = robot.last_seq();
  ASSERT_TRUE(log.Collect([&] { return log.Count(Sent::kDamping, 1) >= 100; }, 60s))
      << "no damping after the command stopped";
  // 2. Not armed; commands resume only once the driver has reported it is not armed, so every one it reads is
  //    read in a cycle after that one, whose status check can only find DAMPING.
  robot.SetPhase(2);
  ASSERT_TRUE(WaitForNotArmed(driver_health, log)) << "the driver never reported not-armed";
  robot.EnterPhase(3);
  const std::size_t phase3_start = log.sent().size();
  ASSERT_TRUE(log.Collect(
      [&] {
        return std::count_if(log.sent().begin() + static_cast<std::ptrdiff_t>(phase3_start), log.sent().end(),
                             [](const Sent& e) { return e.kind == Sent::kDamping; }) >= 100;
      },
      60s));
  ipc::Go2State st{};
  bool got_state = false;
  for (const auto give_up = std::chrono::steady_clock::now() + 30s;
       !(got_state = state.Read(&st)) && std::chrono::steady_clock::now() < give_up;)
    std::this_thread::sleep_for(10ms);
  robot.Stop();
  kill(driver, SIGTERM);
  int status_code = 0;
  waitpid(driver, &status_code, 0);
  reaper.pid = -1;
  const int bad_crc = static_cast<int>(lowcmd.counters().bad_crc);
  ipc::UnlinkStack(stack);

  const std::vector<Sent>& sent = log.sent();
  const ArmedFreshDampings armed =
      JudgeArmedFreshDampings(sent, phase0_end, robot.published_ns(), last_fresh);
  // Command stopped: the cycles that can pass the last command are the one that first read it and those that
  // start within the timeout after its publication, at least the minimum spacing apart: 20 / 1.5 + 1.
  const auto last_passes = std::count_if(sent.begin(), sent.end(), [&](const Sent& e) {
    return e.kind == Sent::kActive && static_cast<int64_t>(e.seq) == last_fresh;
  });
  const auto passed_later = std::count_if(sent.begin(), sent.end(), [&](const Sent& e) {
    return e.kind == Sent::kActive && (static_cast<int64_t>(e.seq) > last_fresh || e.q == kPhase3Q);
  });
  const auto others =
      std::count_if(sent.begin(), sent.end(), [](const Sent& e) { return e.kind == Sent::kOther; });

  std::printf(
      "armed+fresh: %ld passed, %d damping before the first command, %d damping explained by a publication "
      "gap > 20 ms, %d unexplained | stale command: the last one passed %ld time(s), then %ld damping | "
      "not armed: %ld passed, %ld damping | max calf tau sent %.2f N·m\n",
      log.Count(Sent::kActive, 0), armed.before_first, armed.explained, armed.unexplained,
      static_cast<long>(last_passes), log.Count(Sent::kDamping, 1), static_cast<long>(passed_later),
      log.Count(Sent::kDamping, 3), log.max_tau());
  EXPECT_EQ(armed.unexplained, 0) << "the gate damped a fresh command while armed";
  EXPECT_TRUE(armed.actives_in_order) << "passed commands arrived out of order";
  EXPECT_LE(last_passes, kCommandTimeoutNs / kDriverMinSpacingNs + 1)
      << "a stale command must never reach the motors";
  EXPECT_EQ(passed_later, 0) << "nothing passes while the stack is not armed";
  EXPECT_EQ(others, 0) << "every LowCmd is the controller's command or the driver's damping";
  EXPECT_FLOAT_EQ(log.max_tau(), 45.43f) << "calf torque clamped to its limit (go2.md §3.2)";
  EXPECT_EQ(bad_crc, 0);
  ASSERT_TRUE(got_state);
  EXPECT_FLOAT_EQ(st.q[5], 0.5f) << "rt/lowstate reaches go2.state";
  EXPECT_TRUE(WIFEXITED(status_code) && WEXITSTATUS(status_code) == 0) << "clean exit on SIGTERM";
}

// The e-stop path that needs no supervisor (ipc/estop_latch.hpp, issue #19 point 1): the status stays RUNNING
// and the commands fresh and active throughout; the latch alone makes the driver damp. Causal claims, as
// above: a command published after Engage() returned passes at most once (the cycle that had read the latch
// just before), then only damping, with the health status "e-stop"; after Release() commands pass again.
TEST(Go2DriverProcess, TheEStopLatchDampsArmedFreshCommandsUntilReleased) {
  const std::string stack = "go2estop" + std::to_string(getpid());
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  ipc::UnlinkStack(stack);
  ipc::LatestWriter<ipc::SupervisorStatus> status(stack, "supervisor.status");
  ipc::LatestWriter<ipc::Go2Command> command(stack, "go2.command");
  ipc::LatestReader<ipc::ProcessHealth> driver_health(stack, "health.go2-driver");
  ipc::EStopLatch latch(stack);
  Go2DdsConfig dds;
  dds.domain_id = static_cast<uint32_t>(domain);
  Go2DdsParticipant participant(dds);
  LowStateWriter lowstate(participant);
  ReaderOptions ropt = DefaultReaderOptions<LowCmdImage>();
  ropt.reliability = Reliability::kReliable;
  ropt.history_depth = 256;
  LowCmdReader lowcmd(participant, ropt);
  const pid_t driver = fork();
  if (driver == 0) {
    const std::string bin = std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-go2-driver";
    const std::string dom = std::to_string(domain);
    execl(bin.c_str(), bin.c_str(), "--stack", stack.c_str(), "--domain", dom.c_str(), "--clock", "wall",
          "--command-timeout-ms", "200", "--damping-kd", "2.5", nullptr);
    _exit(127);
  }
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } reaper{driver};

  // The robot and the stack: q marks the phase the command was published in (0 before, 1 latched, 2
  // released).
  std::atomic<int> phase{0};
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    LowStateImage img{};
    for (uint32_t tick = 0; !stop; ++tick) {
      img.tick = tick;
      lowstate.Write(img);
      ipc::SupervisorStatus st{};
      st.mode = ipc::SafetyMode::kRunning;
      status.Publish(st, runtime::MonotonicNowNs());
      ipc::Go2Command c{};
      c.mode = ipc::LegCommandMode::kActive;
      for (int i = 0; i < 12; ++i) {
        c.q[i] = static_cast<float>(phase.load());
        c.kp[i] = 33.f;
        c.kd[i] = 1.5f;
      }
      command.Publish(c, runtime::MonotonicNowNs());
      std::this_thread::sleep_for(2ms);
    }
  });
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop = true;
      t.join();
    }
  } joiner{stop, robot};
  // Passed commands per phase mark, and dampings, received until `done` (a hang bound of 60 s).
  std::array<int, 3> passed{};
  int damped = 0;
  auto collect = [&](const auto& done) {
    for (const auto give_up = std::chrono::steady_clock::now() + 60s; !done();) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      if (!lowcmd.WaitForData(50ms)) continue;
      lowcmd.TakeEach([&](const LowCmdImage& cmd) {
        const MotorCmdImage& m = cmd.motor_cmd[0];
        if (m.kp == 33.f) ++passed[static_cast<std::size_t>(std::clamp(static_cast<int>(m.q), 0, 2))];
        if (m.kp == 0.f && m.kd == 2.5f) ++damped;
      });
    }
    return true;
  };
  ASSERT_TRUE(collect([&] { return passed[0] >= 100; })) << "commands never passed";
  latch.Engage(ipc::EStopSource::kTest);
  phase = 1;
  const int damped_before = damped;
  ASSERT_TRUE(collect([&] { return damped - damped_before >= 200; })) << "no damping with the latch engaged";
  ipc::ProcessHealth h{};
  ASSERT_TRUE(driver_health.Read(&h));
  EXPECT_STREQ(h.status_text, "e-stop");
  EXPECT_LE(passed[1], 1) << "a command published after the latch was engaged reached the motors";
  latch.Release();
  phase = 2;
  ASSERT_TRUE(collect([&] { return passed[2] >= 100; })) << "commands did not pass again after the release";
  std::printf("[ result   ] latched: %d passed after the engage, %d damped; released: %d passed\n", passed[1],
              damped - damped_before, passed[2]);
  ipc::UnlinkStack(stack);
}

// Settle, then damp (issue #19 point 4): with the supervisor SETTLING, the driver ignores the controller and
// lowers the legs itself, from the joint angles it measured when SETTLING began to the rest (crouch) pose
// along a smoothstep over --settle-s, under its own PD (--settle-kp, --settle-kd), and holds it; DAMPING then
// damps. Claims, from what the robot receives: no controller command passes once the settle began; the first
// settle targets are the measured angles; the targets reach the rest pose and stay there; the velocity
// targets are nonzero on the way and zero at the end; then DAMPING gives kp = 0.
TEST(Go2DriverProcess, SettlingLowersTheLegsFromWhereTheyAreToTheRestPoseThenDamps) {
  const std::string stack = "go2settle" + std::to_string(getpid());
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  ipc::UnlinkStack(stack);
  ipc::LatestWriter<ipc::SupervisorStatus> status(stack, "supervisor.status");
  ipc::LatestWriter<ipc::Go2Command> command(stack, "go2.command");
  Go2DdsConfig dds;
  dds.domain_id = static_cast<uint32_t>(domain);
  Go2DdsParticipant participant(dds);
  LowStateWriter lowstate(participant);
  ReaderOptions ropt = DefaultReaderOptions<LowCmdImage>();
  ropt.reliability = Reliability::kReliable;
  ropt.history_depth = 256;
  LowCmdReader lowcmd(participant, ropt);
  const pid_t driver = fork();
  if (driver == 0) {
    const std::string bin = std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-go2-driver";
    const std::string dom = std::to_string(domain);
    execl(bin.c_str(), bin.c_str(), "--stack", stack.c_str(), "--domain", dom.c_str(), "--clock", "wall",
          "--command-timeout-ms", "200", "--damping-kd", "2.5", "--settle-s", "0.4", "--settle-kp", "77",
          "--settle-kd", "3.5", nullptr);
    _exit(127);
  }
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } reaper{driver};
  // Standing legs (hip 0.1, thigh 0.9, calf -1.8), a controller asking for kp 33, the mode set by the test.
  const std::array<float, 3> standing = {0.1f, 0.9f, -1.8f};
  const std::array<float, 3> rest = {0.f, 1.36f, -2.65f};
  std::atomic<ipc::SafetyMode> mode{ipc::SafetyMode::kRunning};
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    LowStateImage img{};
    for (int i = 0; i < 12; ++i) img.motor_state[i].q = standing[i % 3];
    for (uint32_t tick = 0; !stop; ++tick) {
      img.tick = tick;
      lowstate.Write(img);
      ipc::SupervisorStatus st{};
      st.mode = mode.load();
      status.Publish(st, runtime::MonotonicNowNs());
      ipc::Go2Command c{};
      c.mode = ipc::LegCommandMode::kActive;
      for (int i = 0; i < 12; ++i) {
        c.kp[i] = 33.f;
        c.kd[i] = 1.5f;
      }
      command.Publish(c, runtime::MonotonicNowNs());
      std::this_thread::sleep_for(2ms);
    }
  });
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop = true;
      t.join();
    }
  } joiner{stop, robot};
  std::vector<LowCmdImage> settle;
  int passed = 0, passed_while_settling = 0, damped_after = 0;
  auto collect = [&](const auto& done) {
    for (const auto give_up = std::chrono::steady_clock::now() + 60s; !done();) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      if (!lowcmd.WaitForData(50ms)) continue;
      lowcmd.TakeEach([&](const LowCmdImage& cmd) {
        const MotorCmdImage& m = cmd.motor_cmd[1];
        // In order (reliable): once the first settle command arrived, no controller command may follow.
        if (m.kp == 33.f) (settle.empty() ? passed : passed_while_settling) += 1;
        if (m.kp == 77.f) settle.push_back(cmd);
        if (m.kp == 0.f && m.kd == 2.5f && mode.load() == ipc::SafetyMode::kDamping) ++damped_after;
      });
    }
    return true;
  };
  ASSERT_TRUE(collect([&] { return passed >= 50; })) << "commands never passed while RUNNING";
  mode = ipc::SafetyMode::kSettling;
  // 0.4 s of motion, then at least 0.2 s of hold at 500 Hz.
  ASSERT_TRUE(collect([&] { return settle.size() >= 300; })) << "no settle command: " << settle.size();
  mode = ipc::SafetyMode::kDamping;
  ASSERT_TRUE(collect([&] { return damped_after >= 50; })) << "no damping after SETTLING";
  EXPECT_EQ(passed_while_settling, 0) << "controller commands passed after the settle began";
  for (int i = 0; i < 12; ++i) {
    const MotorCmdImage& first = settle.front().motor_cmd[i];
    const MotorCmdImage& last = settle.back().motor_cmd[i];
    EXPECT_NEAR(first.q, standing[i % 3], 0.05)
        << "motor " << i << ": the settle starts from where the leg is";
    EXPECT_FLOAT_EQ(last.q, rest[i % 3]) << "motor " << i << ": the settle ends at the rest pose";
    EXPECT_FLOAT_EQ(last.dq, 0.f) << "motor " << i;
    EXPECT_FLOAT_EQ(last.kd, 3.5f) << "motor " << i;
    EXPECT_FLOAT_EQ(last.tau, 0.f) << "motor " << i;
  }
  // On the way: strictly between the two poses, moving towards the rest pose (calf: -1.8 → -2.65).
  const MotorCmdImage& mid = settle[settle.size() / 4].motor_cmd[2];
  EXPECT_LT(mid.q, standing[2]);
  EXPECT_GT(mid.q, rest[2]);
  EXPECT_LT(mid.dq, 0.f);
  std::printf(
      "[ result   ] settle: %zu commands, calf %.3f → %.3f rad; %d controller commands while settling\n",
      settle.size(), settle.front().motor_cmd[2].q, settle.back().motor_cmd[2].q, passed_while_settling);
  ipc::UnlinkStack(stack);
}

// A second commander on the domain (issue #19 point 2: the Go2's sport mode still on, or any program
// publishing rt/lowcmd), from a process of its own (go2_dds_echo --mode commander). The status stays RUNNING
// and the commands fresh and active throughout. Claims: once the driver's health reports the fault ("another
// LowCmd publisher on domain 223: sport mode still on?", state faulted, counter foreign_lowcmd_writers = 1),
// no command published after that passes while the commander runs, only the driver's damping; when the
// commander leaves, the fault clears and commands pass again. Domain 223: no other test uses it.
TEST(Go2DriverProcess, AForeignLowCmdWriterDampsArmedFreshCommandsAndFaultsTheDriverUntilItLeaves) {
  const std::string stack = "go2foreign" + std::to_string(getpid());
  constexpr int kDomain = 223;
  ipc::UnlinkStack(stack);
  ipc::LatestWriter<ipc::SupervisorStatus> status(stack, "supervisor.status");
  ipc::LatestWriter<ipc::Go2Command> command(stack, "go2.command");
  ipc::LatestReader<ipc::ProcessHealth> driver_health(stack, "health.go2-driver");
  Go2DdsConfig dds;
  dds.domain_id = kDomain;
  Go2DdsParticipant participant(dds);
  LowStateWriter lowstate(participant);
  ReaderOptions ropt = DefaultReaderOptions<LowCmdImage>();
  ropt.reliability = Reliability::kReliable;
  ropt.history_depth = 256;
  LowCmdReader lowcmd(participant, ropt);
  auto spawn = [](std::vector<std::string> args) {
    const pid_t pid = fork();
    if (pid == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    return pid;
  };
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      if (pid <= 0) return;
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  };
  Reaper driver{spawn({std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip-go2-driver", "--stack",
                       stack, "--domain", std::to_string(kDomain), "--clock", "wall", "--command-timeout-ms",
                       "200", "--damping-kd", "2.5"})};

  // The robot and the stack: q marks the phase the command was published in (0 alone, 1 commander starting,
  // 2 fault reported, 3 commander gone).
  std::atomic<int> phase{0};
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    LowStateImage img{};
    for (uint32_t tick = 0; !stop; ++tick) {
      img.tick = tick;
      lowstate.Write(img);
      ipc::SupervisorStatus st{};
      st.mode = ipc::SafetyMode::kRunning;
      status.Publish(st, runtime::MonotonicNowNs());
      ipc::Go2Command c{};
      c.mode = ipc::LegCommandMode::kActive;
      for (int i = 0; i < 12; ++i) {
        c.q[i] = static_cast<float>(phase.load());
        c.kp[i] = 33.f;
        c.kd[i] = 1.5f;
      }
      command.Publish(c, runtime::MonotonicNowNs());
      std::this_thread::sleep_for(2ms);
    }
  });
  struct Joiner {
    std::atomic<bool>& stop;
    std::thread& t;
    ~Joiner() {
      stop = true;
      t.join();
    }
  } joiner{stop, robot};
  std::array<int, 4> passed{};
  int damped = 0, foreign = 0;
  auto collect = [&](const auto& done) {
    for (const auto give_up = std::chrono::steady_clock::now() + 60s; !done();) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      if (!lowcmd.WaitForData(50ms)) continue;
      lowcmd.TakeEach([&](const LowCmdImage& cmd) {
        const MotorCmdImage& m = cmd.motor_cmd[0];
        if (m.kp == 33.f) ++passed[static_cast<std::size_t>(std::clamp(static_cast<int>(m.q), 0, 3))];
        if (m.kp == 0.f && m.kd == 2.5f) ++damped;
        if (m.kp == 0.f && m.kd == 0.f && m.q == 9.f) ++foreign;  // the commander's own samples
      });
    }
    return true;
  };
  auto health_shows = [&](uint64_t writers, ipc::ProcessHealth* out) {
    ipc::ProcessHealth h{};
    if (!driver_health.Read(&h)) return false;
    *out = h;
    for (uint32_t k = 0; k < h.num_counters; ++k)
      if (std::string(h.counters[k].name) == "foreign_lowcmd_writers") return h.counters[k].value == writers;
    return false;
  };
  ASSERT_TRUE(collect([&] { return passed[0] >= 100; })) << "commands never passed";
  ipc::ProcessHealth h{};
  ASSERT_TRUE(health_shows(0, &h)) << "no counter foreign_lowcmd_writers = 0 in the driver's health";

  phase = 1;
  const int64_t commander_start = runtime::MonotonicNowNs();
  Reaper commander{spawn(
      {GO2_DDS_ECHO_PATH, "--domain", std::to_string(kDomain), "--mode", "commander", "--seconds", "120"})};
  ASSERT_TRUE(collect([&] { return health_shows(1, &h); })) << "the driver never reported the second writer";
  const double detect_ms = static_cast<double>(runtime::MonotonicNowNs() - commander_start) / 1e6;
  EXPECT_EQ(h.state, ipc::ProcessState::kFaulted);
  EXPECT_EQ(h.fault_code, 1u);
  EXPECT_STREQ(h.status_text, "another LowCmd publisher on domain 223: sport mode still on?");
  phase = 2;
  const int damped_before = damped;
  ASSERT_TRUE(collect([&] { return damped - damped_before >= 200; })) << "no damping with a second commander";
  EXPECT_EQ(passed[2], 0) << "a command published after the fault was reported reached the motors";
  EXPECT_GT(foreign, 0) << "the commander's samples never arrived: it was no second commander";

  kill(commander.pid, SIGTERM);  // a clean exit deletes its participant: the writer is gone at once
  waitpid(commander.pid, nullptr, 0);
  commander.pid = -1;
  phase = 3;
  ASSERT_TRUE(collect([&] { return passed[3] >= 100; }))
      << "commands did not pass again once the commander left";
  ASSERT_TRUE(health_shows(0, &h));
  EXPECT_EQ(h.state, ipc::ProcessState::kRunning);
  EXPECT_EQ(h.fault_code, 0u);
  std::printf(
      "[ result   ] fault reported %.0f ms after the commander was started (process start and discovery "
      "included); %d commands passed while it was reported, %d damped\n",
      detect_ms, passed[2], damped - damped_before);
  RecordProperty("detect_ms", std::to_string(detect_ms));
  ipc::UnlinkStack(stack);
}

}  // namespace
}  // namespace locomanip::go2
