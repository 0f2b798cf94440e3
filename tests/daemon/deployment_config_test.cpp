// Every kind of bad deployment config gives its own precise error: file, line, key path, value and expectation.
#include "daemon/supervisor/deployment_config.hpp"

#include <gtest/gtest.h>

#include "config/loader/config_node.hpp"

namespace locomanip::daemon {
namespace {

constexpr const char* kGood = R"(stack: t1
mode: simulation
clock: lockstep
variables:
  scenario: flat.yaml
supervisor:
  rate_hz: 100
  hang_timeout_s: 0.5
processes:
  - name: clock
    executable: locomanip-clock
    rate_hz: 1000
    clock_master: true
  - name: wbc
    executable: locomanip-wbc
    args: ["--scenario", "${scenario}"]
    rate_hz: 500
    rank: 3
    restart: {policy: on-failure, max_restarts: 2}
    rt: {fifo_priority: 80, cpus: [1]}
    channels:
      - {name: go2.command, max_age_ms: 10}
)";

std::string ErrorOf(const std::string& yaml, const VariableOverrides& vars = {}) {
  try {
    ParseDeploymentConfig(yaml, "cfg/test.yaml", vars);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(DeploymentConfig, GoodConfigParsesWithAllFields) {
  const auto d = ParseDeploymentConfig(kGood, "cfg/test.yaml");
  EXPECT_EQ(d.stack, "t1");
  EXPECT_EQ(d.clock, ClockKind::kLockstep);
  ASSERT_EQ(d.processes.size(), 2u);
  EXPECT_TRUE(d.processes[0].clock_master);
  EXPECT_EQ(d.processes[1].args, (std::vector<std::string>{"--scenario", "flat.yaml"}));
  EXPECT_EQ(d.processes[1].rank, 3);
  EXPECT_EQ(d.processes[1].max_restarts, 2);
  EXPECT_EQ(d.processes[1].rt.fifo_priority, 80);
  ASSERT_EQ(d.processes[1].channels.size(), 1u);
  EXPECT_EQ(d.processes[1].channels[0].max_age_ns, 10'000'000);
}

TEST(DeploymentConfig, VariableOverrideReplacesTheDefault) {
  const auto d = ParseDeploymentConfig(kGood, "cfg/test.yaml", {{"scenario", "blocks.yaml"}});
  EXPECT_EQ(d.processes[1].args[1], "blocks.yaml");
}

TEST(DeploymentConfig, ConfigDirIsPredefinedAsTheFilesDirectory) {
  const auto d = ParseDeploymentConfig(Replace(kGood, "\"${scenario}\"", "\"${config_dir}/s.yaml\""),
                                       "/etc/locomanip/test.yaml");
  EXPECT_EQ(d.processes[1].args[1], "/etc/locomanip/s.yaml");
}

TEST(DeploymentConfig, UnknownKeyNamesTheKeyPathAndLine) {
  const auto e = ErrorOf(Replace(kGood, "    rank: 3", "    rnak: 3"));
  EXPECT_NE(e.find("cfg/test.yaml:18: processes[1].rnak: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("rank"), std::string::npos) << "the error lists the keys that exist: " << e;
}

TEST(DeploymentConfig, MissingRequiredKeyIsNamed) {
  const auto e = ErrorOf(Replace(kGood, "    executable: locomanip-wbc\n", ""));
  EXPECT_NE(e.find("processes[1].executable: required key is missing"), std::string::npos) << e;
}

TEST(DeploymentConfig, WrongTypeShowsTheValueAndTheExpectation) {
  const auto e = ErrorOf(Replace(kGood, "rate_hz: 500", "rate_hz: fast"));
  EXPECT_NE(e.find("cfg/test.yaml:17: processes[1].rate_hz: value \"fast\" is not a number"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number in [0, 10000]"), std::string::npos) << e;
}

TEST(DeploymentConfig, OutOfRangeValueShowsTheRange) {
  const auto e = ErrorOf(Replace(kGood, "fifo_priority: 80", "fifo_priority: 120"));
  EXPECT_NE(e.find("processes[1].rt.fifo_priority: value \"120\" is out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 99]"), std::string::npos) << e;
}

// config/sim.yaml gives its processes the robot's real-time settings through variables (`locomanip bench
// rt`).
TEST(DeploymentConfig, RealTimeSettingsMayComeFromVariables) {
  const std::string text =
      Replace(Replace(kGood, "fifo_priority: 80", "fifo_priority: \"${prio}\", lock_memory: \"${lock}\""),
              "  scenario: flat.yaml\n", "  scenario: flat.yaml\n  prio: \"0\"\n  lock: \"false\"\n");
  const auto d = ParseDeploymentConfig(text, "cfg/test.yaml", {{"prio", "90"}, {"lock", "true"}});
  EXPECT_EQ(d.processes[1].rt.fifo_priority, 90);
  EXPECT_TRUE(d.processes[1].rt.lock_memory);
  const auto off = ParseDeploymentConfig(text, "cfg/test.yaml", {{"prio", "0"}, {"lock", "false"}});
  EXPECT_EQ(off.processes[1].rt.fifo_priority, 0);
  EXPECT_FALSE(off.processes[1].rt.lock_memory);
  const auto bad = [&](const VariableOverrides& vars) {
    try {
      ParseDeploymentConfig(text, "cfg/test.yaml", vars);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string e = bad({{"prio", "120"}, {"lock", "true"}});
  EXPECT_NE(e.find("processes[1].rt.fifo_priority: \"120\" is not an integer in [0, 99]"), std::string::npos)
      << e;
  const std::string b = bad({{"prio", "90"}, {"lock", "maybe"}});
  EXPECT_NE(b.find("processes[1].rt.lock_memory: \"maybe\" is not a boolean"), std::string::npos) << b;
}

TEST(DeploymentConfig, AKeyChannelBoundMayComeFromAVariable) {
  const std::string text = Replace(Replace(kGood, "max_age_ms: 10}", "max_age_ms: \"${bound}\"}"),
                                   "  scenario: flat.yaml\n", "  scenario: flat.yaml\n  bound: \"100\"\n");
  EXPECT_EQ(ParseDeploymentConfig(text, "cfg/test.yaml").processes[1].channels[0].max_age_ns, 100'000'000);
  EXPECT_EQ(
      ParseDeploymentConfig(text, "cfg/test.yaml", {{"bound", "20"}}).processes[1].channels[0].max_age_ns,
      20'000'000);
  try {
    ParseDeploymentConfig(text, "cfg/test.yaml", {{"bound", "0"}});
    FAIL() << "a zero bound was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("channels[0].max_age_ms: \"0\" is not a number in (0, 60000]"),
              std::string::npos)
        << e.what();
  }
}

TEST(DeploymentConfig, ClockSkewBoundDefaultsTo50MsAndIsChecked) {
  EXPECT_EQ(ParseDeploymentConfig(kGood, "cfg/test.yaml").max_clock_skew_ms, 50);
  EXPECT_EQ(
      ParseDeploymentConfig("max_clock_skew_ms: 5\n" + std::string(kGood), "cfg/test.yaml").max_clock_skew_ms,
      5);
  const auto e = ErrorOf("max_clock_skew_ms: -1\n" + std::string(kGood));
  EXPECT_NE(e.find("max_clock_skew_ms: value \"-1\" is out of range"), std::string::npos) << e;
}

TEST(DeploymentConfig, BadEnumListsTheChoices) {
  const auto e = ErrorOf(Replace(kGood, "clock: lockstep", "clock: fast"));
  EXPECT_NE(e.find("clock: value \"fast\" is not one of the choices; expected one of wall | lockstep"),
            std::string::npos)
      << e;
}

TEST(DeploymentConfig, DuplicateProcessNamesAreRefused) {
  const auto e = ErrorOf(Replace(kGood, "name: wbc", "name: clock"));
  EXPECT_NE(e.find("process name \"clock\" is used twice"), std::string::npos) << e;
}

TEST(DeploymentConfig, UndeclaredVariableIsRefusedAtItsKey) {
  const auto e = ErrorOf(Replace(kGood, "${scenario}", "${scenery}"));
  EXPECT_NE(e.find("processes[1].args[1]: variable ${scenery} is not declared"), std::string::npos) << e;
}

TEST(DeploymentConfig, AVariableThatExpandsWithoutBoundIsRefusedAtItsKey) {
  // Each default may use the earlier ones: doubling 30 times would be 16 GiB (found by fuzzing).
  std::string vars = "variables:\n  a0: \"xxxxxxxxxxxxxxxx\"\n";
  for (int i = 1; i < 30; ++i)
    vars += "  a" + std::to_string(i) + ": \"${a" + std::to_string(i - 1) + "}${a" + std::to_string(i - 1) + "}\"\n";
  const auto e = ErrorOf(Replace(kGood, "variables:\n  scenario: flat.yaml\n", vars + "  scenario: flat.yaml\n"));
  EXPECT_NE(e.find("variables.a13: substituting ${a12} makes the value longer than 65536 characters"),
            std::string::npos)
      << e;
}

TEST(DeploymentConfig, AKeyThatIsAListIsAConfigErrorWithItsLine) {
  // yaml-cpp's own conversion error escaped every caller and aborted the supervisor (found by fuzzing).
  const auto e = ErrorOf(Replace(kGood, "mode: simulation\n", "mode: simulation\n? [a, b]\n: 1\n"));
  EXPECT_NE(e.find("cfg/test.yaml:3: (top level): a key is not a plain name"), std::string::npos) << e;
}

TEST(DeploymentConfig, CpusAreAListOrAVariableTextThatMayBeEmpty) {
  const std::string yaml = Replace(Replace(kGood, "  scenario: flat.yaml\n", "  scenario: flat.yaml\n  nmpc_cpus: \"\"\n"),
                                   "rt: {fifo_priority: 80, cpus: [1]}", "rt: {fifo_priority: 80, cpus: \"${nmpc_cpus}\"}");
  EXPECT_TRUE(ParseDeploymentConfig(yaml, "cfg/test.yaml").processes[1].rt.cpus.empty());  // "": no affinity
  EXPECT_EQ(ParseDeploymentConfig(yaml, "cfg/test.yaml", {{"nmpc_cpus", "1,3"}}).processes[1].rt.cpus,
            (std::vector<int>{1, 3}));
  EXPECT_EQ(ParseDeploymentConfig(kGood, "cfg/test.yaml").processes[1].rt.cpus, (std::vector<int>{1}));
  const auto e = ErrorOf(yaml, {{"nmpc_cpus", "1,x"}});
  EXPECT_NE(e.find("processes[1].rt.cpus: \"1,x\" is not a list of CPU numbers"), std::string::npos) << e;
}

TEST(DeploymentConfig, OverrideOfUnknownVariableIsRefused) {
  const auto e = ErrorOf(kGood, {{"sceanrio", "x"}});
  EXPECT_NE(e.find("--var sceanrio=x: the file declares no variable 'sceanrio'"), std::string::npos) << e;
}

TEST(DeploymentConfig, YamlSyntaxErrorHasLineAndColumn) {
  const auto e = ErrorOf("stack: [unclosed\nmode: simulation\n");
  EXPECT_NE(e.find("cfg/test.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(DeploymentConfig, ProductionRefusesAutomaticRearm) {
  std::string y = Replace(kGood, "mode: simulation", "mode: production");
  y = Replace(y, "  hang_timeout_s: 0.5", "  hang_timeout_s: 0.5\n  rearm_after_fault: true");
  const auto e = ErrorOf(y);
  EXPECT_NE(e.find("supervisor.rearm_after_fault: value \"true\" is not allowed in a production deployment"),
            std::string::npos)
      << e;
}

TEST(DeploymentConfig, TwoClockMastersAreRefused) {
  const auto e = ErrorOf(Replace(kGood, "    rank: 3", "    rank: 3\n    clock_master: true"));
  EXPECT_NE(e.find("more than one process has clock_master: true"), std::string::npos) << e;
}

TEST(DeploymentConfig, MissingFileIsNamed) {
  try {
    LoadDeploymentConfig("/nonexistent/deploy.yaml");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/deploy.yaml: cannot open"), std::string::npos);
  }
}

TEST(DeploymentConfig, BlackBoxDefaultsValuesAndErrors) {
  const auto d = ParseDeploymentConfig(kGood, "cfg/test.yaml");
  EXPECT_EQ(d.supervisor.black_box.seconds, 10);  // on by default
  EXPECT_EQ(d.supervisor.black_box.dir, "/tmp/locomanip-blackbox");
  const auto b = ParseDeploymentConfig(
      Replace(kGood, "hang_timeout_s: 0.5", "hang_timeout_s: 0.5\n  black_box: {seconds: 4, after_s: 0, "
                                            "dir: \"${scenario}.d\", max_mb: 8, ring_messages: 100, keep: 3}"),
      "cfg/test.yaml");
  EXPECT_EQ(b.supervisor.black_box.seconds, 4);
  EXPECT_EQ(b.supervisor.black_box.after_s, 0);
  EXPECT_EQ(b.supervisor.black_box.dir, "flat.yaml.d");  // variables are substituted
  EXPECT_EQ(b.supervisor.black_box.max_mb, 8);
  EXPECT_EQ(b.supervisor.black_box.ring_messages, 100);
  EXPECT_EQ(b.supervisor.black_box.keep, 3);
  auto error = [](const std::string& black_box) {
    return ErrorOf(Replace(kGood, "hang_timeout_s: 0.5", "hang_timeout_s: 0.5\n  black_box: " + black_box));
  };
  const std::string negative = error("{seconds: -1}");
  EXPECT_NE(negative.find("supervisor.black_box.seconds"), std::string::npos) << negative;
  const std::string typo = error("{secs: 3}");
  EXPECT_NE(typo.find("secs"), std::string::npos) << typo;
  // 60 s at 100 Hz of even the supervisor's own status and one health record need 6.9 MB.
  const std::string small = error("{seconds: 60, max_mb: 2}");
  EXPECT_NE(small.find("supervisor.black_box.max_mb"), std::string::npos) << small;
  EXPECT_NE(small.find("at least 6.9"), std::string::npos) << small;
  const std::string empty_dir = error("{dir: \"\"}");
  EXPECT_NE(empty_dir.find("supervisor.black_box.dir"), std::string::npos) << empty_dir;
}

}  // namespace
}  // namespace locomanip::daemon
