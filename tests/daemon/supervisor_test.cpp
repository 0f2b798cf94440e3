// The supervisor against real child processes: start-up to STANDBY, operator requests through the CLI, restart
// of a killed child, hang detection of a SIGSTOPped child → FAULT → DAMPING, crash loops stopping at the policy
// limit, stale key channels, health exit codes, clean shutdown with no leaked segments.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <cstdio>

#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

using ipc::SafetyMode;
using ipc::SupervisedState;

// Two wall-clock processes. The supervisor's wall-clock verdicts are set so that only what a test is about
// can trigger them: on a loaded machine a process may be descheduled for hundreds of ms (platform.md), and
// its achieved rate on the wall clock drops with the load. So the rate band is as wide as the configuration
// allows (SlowButLiveProcessIsReportedNotKilled tests the band), and the hang timeout bounds only a real
// hang, except in the test that stops a process on purpose (TwoProcesses(hang_timeout_s)).
std::string TwoProcesses(double hang_timeout_s = 10.0) {
  return R"(stack: {stack}
mode: simulation
supervisor:
  rate_hz: 100
  hang_timeout_s: )" +
         std::to_string(hang_timeout_s) + R"(
  rate_tolerance: 0.99
  rate_grace_s: 1.0
  startup_timeout_s: 30
processes:
  - name: alpha
    executable: {test_bin}/fake_process
    rate_hz: 200
    args: ["--write-channel", "alpha.state"]
    restart: {policy: on-failure, max_restarts: 3, window_s: 60, backoff_s: 0.05}
    channels:
      - {name: alpha.state, max_age_ms: 5000}
  - name: beta
    executable: {test_bin}/fake_process
    rate_hz: 100
    restart: {policy: on-failure, max_restarts: 3, window_s: 60, backoff_s: 0.05}
)";
}
const std::string kTwoProcesses = TwoProcesses();

bool ModeIs(const tools::StackSnapshot& s, SafetyMode m) { return s.running && s.status.mode == m; }

// A lockstep stack's head: the clock master, and wall-clock verdicts that bound only a real hang (60 s); the
// processes follow.
std::string LockstepStack(double rate_tolerance) {
  return R"(stack: {stack}
mode: simulation
clock: lockstep
supervisor: {startup_timeout_s: 60, rate_grace_s: 0.5, rate_tolerance: )" +
         std::to_string(rate_tolerance) + R"(, auto_arm: true, hang_timeout_s: 60,
             evict_after_s: 60}
processes:
  - name: clock
    executable: {bin}/locomanip-clock
    rate_hz: 1000
    clock_master: true)";
}

TEST(Supervisor, StartsEveryProcessAndReachesStandbyThenArmsAndDampsOnRequest) {
  StackHarness h(kTwoProcesses);
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60, &s)) << h.Log();
  ASSERT_EQ(s.processes.size(), 2u);
  for (const auto& p : s.processes) EXPECT_EQ(p.supervised.state, SupervisedState::kRunning) << p.supervised.name;

  auto arm = RunShell(h.Cli("arm"));
  EXPECT_EQ(arm.exit_code, 0) << arm.output;
  EXPECT_NE(arm.output.find("accepted: armed (mode ARMED)"), std::string::npos) << arm.output;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kRunning); }, 60)) << h.Log();

  auto damp = RunShell(h.Cli("damp"));
  EXPECT_EQ(damp.exit_code, 0) << damp.output;
  EXPECT_NE(damp.output.find("mode DAMPING"), std::string::npos) << damp.output;
  auto arm_again = RunShell(h.Cli("arm"));
  EXPECT_EQ(arm_again.exit_code, 1) << "arming from DAMPING must be refused: " << arm_again.output;
  EXPECT_NE(arm_again.output.find("refused"), std::string::npos);
  auto clear = RunShell(h.Cli("clear"));
  EXPECT_EQ(clear.exit_code, 0) << clear.output;
  EXPECT_NE(clear.output.find("mode STANDBY"), std::string::npos) << clear.output;
}

// The e-stop never hangs (issue #19 point 1): with the supervisor SIGSTOPped, `locomanip damp` engages the
// stack's latch (which both drivers' gates read every cycle) and returns, instead of waiting for an answer
// that cannot come; resumed, the supervisor goes to DAMPING naming the latch, refuses to arm while it holds,
// and `clear` releases both. With the supervisor gone (SIGKILL), `damp` still engages the latch. The
// wall-time bound checked is loose (2 s, a hang bound); the figure is printed.
TEST(Supervisor, DampLatchesTheDriversAndReturnsWhenTheSupervisorIsStoppedOrGone) {
  StackHarness h(kTwoProcesses);
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60)) << h.Log();
  ASSERT_EQ(RunShell(h.Cli("arm")).exit_code, 0);
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kRunning); }, 60)) << h.Log();

  ASSERT_EQ(kill(h.pid(), SIGSTOP), 0);
  const auto start = std::chrono::steady_clock::now();
  const auto damp = RunShell(h.Cli("damp"));
  const double took_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  kill(h.pid(), SIGCONT);
  std::printf("[ result   ] locomanip damp with the supervisor stopped: exit %d after %.0f ms\n",
              damp.exit_code, took_ms);
  EXPECT_EQ(damp.exit_code, 0) << damp.output;
  EXPECT_NE(damp.output.find("e-stop latch engaged"), std::string::npos) << damp.output;
  EXPECT_NE(damp.output.find("did not answer within 150 ms"), std::string::npos) << damp.output;
  EXPECT_LT(took_ms, 2000.0);
  EXPECT_TRUE(ipc::EStopLatch(h.stack()).engaged());

  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kDamping); }, 30, &s)) << h.Log();
  EXPECT_NE(std::string(s.status.reason).find("e-stop latched by locomanip damp"), std::string::npos)
      << s.status.reason;
  const auto arm = RunShell(h.Cli("arm"));
  EXPECT_EQ(arm.exit_code, 1) << "armed with the latch engaged: " << arm.output;
  const auto clear = RunShell(h.Cli("clear"));
  EXPECT_EQ(clear.exit_code, 0) << clear.output;
  EXPECT_NE(clear.output.find("e-stop latch released"), std::string::npos) << clear.output;
  EXPECT_NE(clear.output.find("mode STANDBY"), std::string::npos) << clear.output;
  EXPECT_FALSE(ipc::EStopLatch(h.stack()).engaged());

  ASSERT_EQ(kill(h.pid(), SIGKILL), 0);
  waitpid(h.pid(), nullptr, 0);
  const auto gone = RunShell(h.Cli("damp"));
  EXPECT_EQ(gone.exit_code, 0) << gone.output;
  EXPECT_NE(gone.output.find("only the latch was engaged"), std::string::npos) << gone.output;
  EXPECT_TRUE(ipc::EStopLatch(h.stack()).engaged());
}

// The health verdict `locomanip health` prints: the exit code says what the JSON's "healthy" says (0 / 1, 2
// for no stack). The CLI judges each process's achieved rate against ±25 % of nominal, on the wall clock
// here, which a loaded machine can push out of band for a while; so the verdict is polled for up to 30 s
// (normally the first answer is healthy), and an unhealthy verdict is accepted only with no other reason than
// a rate out of band.
TEST(Supervisor, HealthCliExitCodesAndJsonDescribeTheStack) {
  StackHarness h(kTwoProcesses);
  auto none = RunShell(h.Cli("health"));
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("no locomanip stack"), std::string::npos) << none.output;
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 30)) << h.Log();
  // Let the rate windows fill.
  ASSERT_TRUE(h.WaitFor(
      [](const auto& s) {
        for (const auto& p : s.processes)
          if (!p.has_health || p.health.achieved_rate_hz <= 0) return false;
        return true;
      },
      30));
  // `health --json` read with the project's JSON library: its "healthy" flag, and whether every reason in
  // "unhealthy_reasons" is a rate out of band.
  auto health_json = [](const std::string& text) {
    record::Json j;
    std::string error;
    return record::ParseJson(text, &j, &error) && j.is_object() ? j : record::Json::object();
  };
  auto healthy_in = [&](const std::string& text) { return health_json(text).value("healthy", false); };
  auto only_rate_reasons = [&](const std::string& text) {
    const record::Json j = health_json(text);
    if (!j.contains("unhealthy_reasons") || !j["unhealthy_reasons"].is_array()) return false;
    for (const auto& reason : j["unhealthy_reasons"])
      if (!reason.is_string() || reason.get<std::string>().find("rate out of band") == std::string::npos)
        return false;
    return true;
  };
  CommandResult ok;
  for (const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);;) {
    ok = RunShell(h.Cli("health --json"), /*separate_stderr=*/true);  // stdout: the JSON alone
    if (ok.exit_code == 0 || std::chrono::steady_clock::now() > give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_EQ(ok.exit_code, healthy_in(ok.output) ? 0 : 1) << ok.output;
  if (ok.exit_code != 0) {
    EXPECT_TRUE(only_rate_reasons(ok.output))
        << "unhealthy for another reason than a wall-clock rate: " << ok.output;
  }
  for (const char* key : {"\"mode\":{\"name\":\"STANDBY\"", "\"processes\":[", "\"name\":\"alpha\"",
                          "\"nominal_rate_hz\":200", "\"achieved_rate_hz\":", "\"cycle_us\":{\"last\":",
                          "\"deadline_misses\":", "\"restarts\":0", "\"healthy\":"}) {
    EXPECT_NE(ok.output.find(key), std::string::npos) << key << " missing in " << ok.output;
  }
  auto table = RunShell(h.Cli("health"));
  EXPECT_TRUE(table.exit_code == 0 || table.exit_code == 1) << table.output;
  EXPECT_EQ(table.exit_code == 0, table.output.find("\nhealthy\n") != std::string::npos) << table.output;
  EXPECT_NE(table.output.find("alpha"), std::string::npos);
  EXPECT_NE(table.output.find("mode STANDBY"), std::string::npos) << table.output;
  RunShell(h.Cli("damp"));
  auto bad = RunShell(h.Cli("health"));
  EXPECT_EQ(bad.exit_code, 1) << "DAMPING is not healthy: " << bad.output;
}

TEST(Supervisor, KilledChildIsRestartedAndHealthShowsTheRestart) {
  StackHarness h(kTwoProcesses);
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60, &s)) << h.Log();
  const pid_t victim = h.Process(s, "beta")->supervised.pid;
  ASSERT_GT(victim, 0);
  kill(victim, SIGKILL);
  ASSERT_TRUE(h.WaitFor(
      [&](const auto& s) {
        const auto* p = h.Process(s, "beta");
        return p && p->supervised.restarts == 1 && p->supervised.state == SupervisedState::kRunning &&
               p->supervised.pid != victim;
      },
      60, &s))
      << h.Log();
  // A critical process died: the stack went FAULT → DAMPING and says why.
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kDamping); }, 60, &s));
  EXPECT_NE(std::string(s.status.reason).find("beta killed by signal 9"), std::string::npos) << s.status.reason;
  auto json = RunShell(h.Cli("health --json"));
  EXPECT_NE(json.output.find("\"name\":\"beta\",\"pid\":"), std::string::npos);
  EXPECT_NE(json.output.find("\"restarts\":1"), std::string::npos) << json.output;
  // Its cause is gone (restarted, running): clear is accepted.
  auto clear = RunShell(h.Cli("clear"));
  EXPECT_EQ(clear.exit_code, 0) << clear.output;
}

// The hang timeout is a wall-clock verdict: 2 s here, so that the stopped process is found and one merely
// starved for hundreds of ms by a loaded machine is not; the deadlines only bound a hang.
TEST(Supervisor, StoppedChildIsDetectedAsHungAndTheStackDamps) {
  StackHarness h(TwoProcesses(2.0));
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60, &s)) << h.Log();
  RunShell(h.Cli("arm"));
  const pid_t victim = h.Process(s, "alpha")->supervised.pid;
  kill(victim, SIGSTOP);
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kDamping); }, 60, &s)) << h.Log();
  const std::string reason = s.status.reason;
  EXPECT_NE(reason.find("alpha is hung: heartbeat stopped"), std::string::npos) << reason;
  // The hung process is killed and restarted per policy.
  ASSERT_TRUE(h.WaitFor(
      [&](const auto& s) {
        const auto* p = h.Process(s, "alpha");
        return p && p->supervised.restarts >= 1 && p->supervised.state == SupervisedState::kRunning;
      },
      60))
      << h.Log();
  EXPECT_NE(h.Log().find("FAULT"), std::string::npos) << "the log records the FAULT transition";
}

// A process that beats but runs below its rate band (35 ms of work in a 20 ms period: at most 25 Hz of 50, on
// any machine and at any load) is reported, not killed: a restart would not give it back its rate. (The hang
// timeout, 10 s, only bounds a hang: a load stall must not pass for the killer this test rules out.)
TEST(Supervisor, SlowButLiveProcessIsReportedNotKilled) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 30, hang_timeout_s: 10.0, rate_grace_s: 0.5, rate_tolerance: 0.25}
processes:
  - name: planner
    executable: {test_bin}/fake_process
    rate_hz: 50
    critical: false
    args: ["--work-ms", "35"]
    restart: {policy: on-failure, max_restarts: 3, window_s: 60, backoff_s: 0.05}
)");
  h.Start();
  ASSERT_TRUE(
      h.WaitFor([&](const auto&) { return h.Log().find("planner runs at") != std::string::npos; }, 60))
      << h.Log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a killer would have struck by now
  const tools::StackSnapshot s = h.Snapshot();
  const auto* p = h.Process(s, "planner");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->supervised.restarts, 0u) << h.Log();
  EXPECT_EQ(p->supervised.state, SupervisedState::kRunning) << h.Log();
  EXPECT_EQ(h.Log().find("killing it"), std::string::npos) << h.Log();
  const std::string log = h.Log();
  EXPECT_EQ(log.find("planner runs at"), log.rfind("planner runs at")) << "reported once, when it starts";
}

TEST(Supervisor, CrashLoopStopsAtThePolicyLimit) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 30, hang_timeout_s: 10.0}
processes:
  - name: crasher
    executable: {test_bin}/fake_process
    rate_hz: 100
    args: ["--abort-after", "0.05"]
    restart: {policy: on-failure, max_restarts: 2, window_s: 60, backoff_s: 0.02, backoff_max_s: 0.1}
)");
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor(
      [&](const auto& s) {
        const auto* p = h.Process(s, "crasher");
        return p && p->supervised.state == SupervisedState::kFailed;
      },
      60, &s))
      << h.Log();
  const auto* p = h.Process(s, "crasher");
  EXPECT_EQ(p->supervised.restarts, 2u);
  EXPECT_NE(std::string(p->supervised.reason).find("crash loop"), std::string::npos) << p->supervised.reason;
  EXPECT_TRUE(ModeIs(s, SafetyMode::kDamping) || ModeIs(s, SafetyMode::kFault)) << ipc::ToString(s.status.mode);
  // It stays failed: no further restarts.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  s = h.Snapshot();
  EXPECT_EQ(h.Process(s, "crasher")->supervised.restarts, 2u);
}

TEST(Supervisor, StaleKeyChannelFaultsTheStackWithTheChannelNamed) {
  StackHarness h(R"(stack: {stack}
mode: simulation
supervisor: {startup_timeout_s: 30, rate_grace_s: 0.3, hang_timeout_s: 10.0, rate_tolerance: 0.99}
processes:
  - name: writer
    executable: {test_bin}/fake_process
    rate_hz: 100
    args: ["--write-channel", "writer.state", "--stall-writes-after", "1.0"]
    channels:
      - {name: writer.state, max_age_ms: 100}
)");
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60)) << h.Log();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kDamping); }, 60, &s)) << h.Log();
  EXPECT_NE(std::string(s.status.reason).find("channel writer.state (written by writer) is stale"), std::string::npos)
      << s.status.reason;
}

TEST(Supervisor, NormalStopLeavesNoSegmentAndStaleOnesAreReclaimedAtStart) {
  StackHarness h(kTwoProcesses);
  // A leftover from a crashed run: a segment of this stack whose writer is dead.
  pid_t p = fork();
  if (p == 0) {
    ipc::LatestWriter<ipc::SupervisorStatus> w(h.stack(), "leftover");
    _exit(0);
  }
  waitpid(p, nullptr, 0);
  ASSERT_EQ(ipc::ListChannels(h.stack()).size(), 1u);
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60)) << h.Log();
  for (const auto& c : ipc::ListChannels(h.stack())) EXPECT_NE(c, "leftover");
  EXPECT_NE(h.Log().find("reclaimed 1 stale shared-memory segments"), std::string::npos) << h.Log();
  EXPECT_EQ(h.Stop(), 0);
  EXPECT_TRUE(ipc::ListChannels(h.stack()).empty()) << "segments left after a normal stop";
}

TEST(Supervisor, SecondInstanceOfARunningStackRefusesToStart) {
  StackHarness h(kTwoProcesses);
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60)) << h.Log();
  auto second = RunShell(BinDir() + "/locomanip-supervisor --config " + h.config());
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.output.find("is already running"), std::string::npos) << second.output;
}

TEST(Supervisor, BadConfigIsReportedWithFileKeyAndExpectation) {
  auto r = RunShell(BinDir() + "/locomanip-supervisor --config /nonexistent.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("configuration error: /nonexistent.yaml: cannot open"), std::string::npos) << r.output;
}

// A critical preflight finding (daemon/preflight/): a production deployment whose DDS interface is `lo` but
// whose robot must be in 192.168.123.0/24. The stack comes up (nothing damps), the start-up log names the
// finding and its fix, and `arm` is refused with the finding in the reason; the same deployment with a subnet
// `lo` is in arms, so it is the finding that refuses.
std::string ProductionOnLo(const std::string& subnet) {
  std::string yaml = TwoProcesses();
  yaml.replace(yaml.find("mode: simulation"), 16,
               "mode: production\nvariables: {dds_interface: lo, robot_subnet: " + subnet + "}");
  return yaml;
}

TEST(Supervisor, ACriticalPreflightFindingRefusesArmingWithTheFindingNamed) {
  StackHarness h(ProductionOnLo("192.168.123.0/24"));
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60, &s)) << h.Log();
  EXPECT_NE(std::string(s.status.reason).find("arming refused: preflight dds.interface"), std::string::npos)
      << s.status.reason;
  const std::string log = h.Log();
  EXPECT_NE(log.find("preflight dds.interface: problem (critical: arming refused): lo is up but carries "
                     "127.0.0.1/8, none in the robot's subnet 192.168.123.0/24"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("fix: give it an address there: `ip addr add 192.168.123.99/24 dev lo`"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("preflight shm: ok"), std::string::npos) << "every finding is logged: " << log;
  auto arm = RunShell(h.Cli("arm"));
  EXPECT_EQ(arm.exit_code, 1) << arm.output;
  EXPECT_NE(
      arm.output.find("cannot arm: preflight dds.interface: lo is up but carries 127.0.0.1/8, none in the "
                      "robot's subnet 192.168.123.0/24"),
      std::string::npos)
      << arm.output;
  EXPECT_TRUE(ModeIs(h.Snapshot(), SafetyMode::kStandby));
}

TEST(Supervisor, WithoutACriticalPreflightFindingTheSameProductionStackArms) {
  StackHarness h(ProductionOnLo("127.0.0.0/8"));
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return ModeIs(s, SafetyMode::kStandby); }, 60)) << h.Log();
  auto arm = RunShell(h.Cli("arm"));
  EXPECT_EQ(arm.exit_code, 0) << arm.output << h.Log();
  EXPECT_NE(arm.output.find("accepted: armed"), std::string::npos) << arm.output;
}

// On the lockstep clock rates are in simulated time, exact whatever the load. The supervisor's wall-clock
// verdicts (a hang: 60 s without progress; an eviction from the clock: 60 s) are set to bound only a real
// hang, so that the RUNNING mode the test waits for depends on no timing: a participant merely slowed down by
// the machine's load is neither killed nor evicted.
TEST(Supervisor, LockstepStackRunsEveryProcessAtItsNominalSimulatedRate) {
  StackHarness h(LockstepStack(0.02) + R"(
  - name: fast
    executable: {test_bin}/fake_process
    rate_hz: 500
    rank: 0
  - name: slow
    executable: {test_bin}/fake_process
    rate_hz: 60
    rank: 2
)");
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor([](const auto& s) {
    // auto_arm: time starts once the stack is ARMED (deterministic start), then RUNNING.
    if (!ModeIs(s, SafetyMode::kRunning) || s.clock_now_ns < 3'000'000'000LL) return false;
    for (const auto& p : s.processes)
      if (!p.has_health || p.health.achieved_rate_hz <= 0) return false;
    return true;
  }, 120, &s)) << h.Log();
  EXPECT_TRUE(s.lockstep);
  for (const auto& p : s.processes) {
    EXPECT_NEAR(p.health.achieved_rate_hz, p.supervised.nominal_rate_hz, 0.01 * p.supervised.nominal_rate_hz)
        << p.supervised.name;
    EXPECT_EQ(p.health.overruns, 0u) << "no overrun is possible on the lockstep clock: " << p.supervised.name;
  }
}

// On the lockstep clock a restart backoff is also counted in simulated time: a restarted process is away at
// least its backoff of the robot's time, however slowly the machine runs the simulation (a 0.2 s wall backoff
// was a few tens of ms of robot time on a loaded VM, and the WBC then never reached the settle the NMPC-kill
// test is about). `drag` makes the clock run at about 0.4x real time (500 Hz, 5 ms of work per cycle), so a
// wall-only backoff of 0.5 s would bring "victim" back after about 0.2 s of simulated time.
TEST(Supervisor, LockstepRestartBackoffCountsSimulatedTime) {
  StackHarness h(LockstepStack(0.99) + R"(
  - name: drag
    executable: {test_bin}/fake_process
    rate_hz: 500
    rank: 0
    args: ["--work-ms", "5"]
  - name: victim
    executable: {test_bin}/fake_process
    rate_hz: 50
    rank: 1
    critical: false
    restart: {policy: on-failure, max_restarts: 3, window_s: 60, backoff_s: 0.5}
)");
  h.Start();
  tools::StackSnapshot s;
  ASSERT_TRUE(h.WaitFor(
      [](const auto& s) { return ModeIs(s, SafetyMode::kRunning) && s.clock_now_ns > 500'000'000LL; }, 120,
      &s))
      << h.Log();
  const pid_t victim = h.Process(s, "victim")->supervised.pid;
  ASSERT_GT(victim, 0);
  const int64_t clock_at_kill = s.clock_now_ns;
  const auto wall_at_kill = std::chrono::steady_clock::now();
  kill(victim, SIGKILL);
  ASSERT_TRUE(h.WaitFor(
      [&](const auto& s) {
        const auto* p = h.Process(s, "victim");
        return p && p->supervised.restarts == 1 && p->supervised.pid != victim && p->supervised.pid > 0;
      },
      120, &s))
      << h.Log();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_at_kill).count();
  const double sim_s = static_cast<double>(s.clock_now_ns - clock_at_kill) * 1e-9;
  // Both clocks have counted the backoff (the snapshot that saw the restart was taken after it).
  EXPECT_GE(sim_s, 0.5) << "restarted after " << sim_s << " s of simulated time, " << wall_s
                        << " s of wall time";
  EXPECT_GE(wall_s, 0.5);
}

}  // namespace
}  // namespace locomanip::test
