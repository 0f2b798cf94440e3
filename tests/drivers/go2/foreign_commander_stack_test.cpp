// A second commander on the stack's DDS domain, end to end (issue #19 point 2): the supervisor, the
// simulator and the Go2 driver as real processes on the wall clock (as on the robot), a second rt/lowcmd
// writer from a process of its own (go2_dds_echo --mode commander, standing in for the Go2's sport mode), and
// the operator's CLI. Claims:
//   - in STANDBY, the second writer takes the stack to DAMPING with the reason "go2-driver reports a fault:
//     another LowCmd publisher on domain 225: sport mode still on?"; `locomanip arm` and `clear` are refused
//     with it while it is there; `locomanip health` (table and --json) names it;
//   - once it has left, `clear` and `arm` are accepted and the stack runs;
//   - a second writer appearing while RUNNING takes the stack to FAULT → DAMPING with the same reason (the
//     time from starting it to DAMPING is printed and recorded);
//   - the simulator's summary counts the writers it heard as distinct, never more than there were, and
//     samples from others exactly when it heard another.
// Only causal claims; the time is reported, not asserted (tests/README.md). Domain 225: no other test uses
// it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/runtime/clock.hpp"
#include "ipc/messages/system.hpp"
#include "shell_command.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

constexpr const char* kReason = "another LowCmd publisher on domain 225: sport mode still on?";

// The simulated robot and its Go2 driver on the wall clock, armed by the operator. No controller: the driver
// damps (command-stale) whatever the mode, which is all this test needs of the legs. The wall-clock verdicts
// bound only a real hang (platform.md: processes stall for hundreds of ms under load).
std::string Deployment() {
  return R"(stack: {stack}
mode: simulation
clock: wall
supervisor:
  rate_hz: 100
  startup_timeout_s: 60
  hang_timeout_s: 30
  rate_tolerance: 0.99
  rate_grace_s: 2
  auto_arm: false
  black_box: {seconds: 0}
processes:
  - name: sim
    executable: {bin}/locomanip-sim
    rate_hz: 1000
    clock_master: true
    args: ["--scenario", ")" +
         std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) +
         R"(/config/scenarios/stand_up.yaml", "--duration", "0", "--dds-domain", "225",
           "--summary-json", "/tmp/locomanip_test_{stack}/sim_summary.json"]
  - name: go2-driver
    executable: {bin}/locomanip-go2-driver
    rate_hz: 500
    rank: 0
    args: ["--domain", "225", "--check-head", "--supervisor-timeout-ms", "3000"]
)";
}

// A second commander on domain 225 in a process of its own; SIGTERM on destruction (a clean exit deletes its
// participant, so its writer is gone at once rather than at the lease's expiry).
class Commander {
 public:
  Commander() {
    pid_ = fork();
    if (pid_ == 0) {
      execl(GO2_DDS_ECHO_PATH, GO2_DDS_ECHO_PATH, "--domain", "225", "--mode", "commander", "--seconds",
            "300", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Commander() { Stop(); }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

bool ModeIs(const tools::StackSnapshot& s, ipc::SafetyMode m) {
  return s.running && s.status.mode == m;
}

// The driver's counter foreign_lowcmd_writers, -1 without one.
double ForeignWriters(const StackHarness& h, const tools::StackSnapshot& s) {
  const tools::ProcessSnapshot* p = h.Process(s, "go2-driver");
  if (p == nullptr || !p->has_health) return -1;
  for (uint32_t k = 0; k < p->health.num_counters && k < ipc::kMaxHealthCounters; ++k)
    if (std::string(p->health.counters[k].name) == "foreign_lowcmd_writers")
      return static_cast<double>(p->health.counters[k].value);
  return -1;
}

TEST(Go2ForeignCommanderStack, ArmingIsRefusedAndARunningStackDampsWhileASecondLowCmdWriterIsOnTheDomain) {
  StackHarness h(Deployment());
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& x) { return ModeIs(x, ipc::SafetyMode::kStandby); }, 90, &s))
      << "mode " << ipc::ToString(s.status.mode) << ": " << s.status.reason << "\n"
      << h.Log();
  ASSERT_EQ(ForeignWriters(h, s), 0) << "the driver exports no foreign_lowcmd_writers counter";

  // 1. A second writer while the stack waits to be armed.
  {
    Commander commander;
    ASSERT_TRUE(h.WaitFor([](const auto& x) { return ModeIs(x, ipc::SafetyMode::kDamping); }, 60, &s))
        << "mode " << ipc::ToString(s.status.mode) << ": " << s.status.reason << "\n"
        << h.Log();
    EXPECT_EQ(std::string(s.status.reason), std::string("go2-driver reports a fault: ") + kReason);
    const CommandResult arm = RunShell(h.Cli("arm --timeout 5"));
    EXPECT_EQ(arm.exit_code, 1) << arm.output;
    EXPECT_NE(arm.output.find(kReason), std::string::npos) << arm.output;
    std::printf("[ result   ] locomanip arm: %s", arm.output.c_str());
    const CommandResult clear = RunShell(h.Cli("clear --timeout 5"));
    EXPECT_EQ(clear.exit_code, 1) << clear.output;
    EXPECT_NE(
        clear.output.find(std::string("fault cause still present: go2-driver reports a fault: ") + kReason),
        std::string::npos)
        << clear.output;
    const CommandResult table = RunShell(h.Cli("health"));
    EXPECT_EQ(table.exit_code, 1) << table.output;
    EXPECT_NE(table.output.find(std::string("go2-driver reports a fault: ") + kReason), std::string::npos)
        << table.output;
    const CommandResult json = RunShell(h.Cli("health --json"), /*separate_stderr=*/true);
    EXPECT_NE(json.output.find(kReason), std::string::npos) << json.output;
    EXPECT_EQ(JsonNumber(json.output, "foreign_lowcmd_writers"), 1) << json.output;
  }

  // 2. It has left: the fault clears and the stack can be armed.
  ASSERT_TRUE(h.WaitFor([&](const auto& x) { return ForeignWriters(h, x) == 0; }, 60, &s))
      << "the driver still counts the writer that left";
  // The supervisor may have read the driver's previous record in the cycle that serves the request (a cycle
  // descheduled between its health check and its requests on a loaded machine): ask again until it has seen
  // the new one. Every refusal must still be the writer's.
  CommandResult clear;
  for (int i = 0; i < 50; ++i) {
    clear = RunShell(h.Cli("clear --timeout 5"));
    if (clear.exit_code == 0) break;
    EXPECT_NE(clear.output.find(kReason), std::string::npos) << clear.output;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(clear.exit_code, 0) << clear.output;
  const CommandResult arm = RunShell(h.Cli("arm --timeout 5"));
  ASSERT_EQ(arm.exit_code, 0) << arm.output;
  ASSERT_TRUE(h.WaitFor([](const auto& x) { return ModeIs(x, ipc::SafetyMode::kRunning); }, 60, &s))
      << "mode " << ipc::ToString(s.status.mode) << ": " << s.status.reason;

  // 3. A second writer appears while the stack runs.
  const int64_t start = runtime::MonotonicNowNs();
  Commander commander;
  ASSERT_TRUE(h.WaitFor(
      [](const auto& x) {
        return ModeIs(x, ipc::SafetyMode::kDamping) || ModeIs(x, ipc::SafetyMode::kFault);
      },
      60, &s))
      << "mode " << ipc::ToString(s.status.mode) << ": " << s.status.reason;
  const double to_fault_ms = static_cast<double>(runtime::MonotonicNowNs() - start) / 1e6;
  ASSERT_TRUE(h.WaitFor([](const auto& x) { return ModeIs(x, ipc::SafetyMode::kDamping); }, 10, &s));
  EXPECT_EQ(std::string(s.status.reason), std::string("go2-driver reports a fault: ") + kReason);
  std::printf(
      "[ result   ] RUNNING → DAMPING %.0f ms after the second writer's process was started "
      "(process start, DDS discovery, the driver's 100 ms poll, its health publication and the "
      "supervisor's 10 ms cycle)\n",
      to_fault_ms);
  RecordProperty("running_to_damping_ms", std::to_string(to_fault_ms));
  commander.Stop();
  EXPECT_EQ(h.Stop(), 0);

  // 4. The simulator's own record: the writers it told apart, never more than there were (the driver and two
  // commanders), and samples from others exactly when it heard another. Which commanders it heard is not
  // guaranteed: each lives only as long as the steps above take, and a simulator descheduled through that
  // window discovers it after it has gone (the second, alive about 130 ms, was missed in 1 of 20 repeats of
  // the suite under stress-ng --cpu 2, docs/results/s22-stress-repeats). That the simulator counts a second
  // writer it has heard is SimWire.ASecondLowCmdWriterIsCountedInTheSummary's claim, which waits for it.
  std::ifstream in("/tmp/locomanip_test_" + h.stack() + "/sim_summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), {});
  const double writers = JsonNumber(summary, "lowcmd_writers_seen");
  const double from_others = JsonNumber(summary, "lowcmd_samples_from_other_writers");
  EXPECT_GE(writers, 1) << summary;
  EXPECT_LE(writers, 3) << summary;
  EXPECT_EQ(writers >= 2, from_others >= 1) << summary;
  std::printf("[ result   ] the simulator told %.0f LowCmd writers apart, %.0f samples from others\n",
              writers, from_others);
}

}  // namespace
}  // namespace locomanip::test
