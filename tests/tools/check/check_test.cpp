// `locomanip check` beyond the supervisor's own checks (tests/daemon/preflight_test.cpp): a broken deployment
// file, the DDS domain on real Cyclone DDS (go2_dds_echo plays the robot and, with --mode commander, a second
// LowCmd publisher), the exit-code and JSON semantics, and the command itself on config/sim.yaml.
//
// DDS domains 227 (nobody there), 228 (the command on sim.yaml) and 229 (a second commander): no other test
// uses them (tests/README.md lists the domains taken).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "daemon/preflight/criticality.hpp"
#include "daemon/preflight/deployment_facts.hpp"
#include "record/json.hpp"
#include "shell_command.hpp"
#include "tools/check/check_runner.hpp"
#include "tools/check/config_check.hpp"
#include "tools/check/dds_domain_check.hpp"
#include "tools/check/report.hpp"

namespace locomanip::tools {
namespace {

using namespace std::chrono_literals;
using preflight::Finding;
using preflight::Status;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// go2_dds_echo in a child process, killed at the end.
class Echo {
 public:
  explicit Echo(std::vector<std::string> args) {
    static std::string path = GO2_DDS_ECHO_PATH;
    args.insert(args.begin(), path);
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(path.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~Echo() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }

 private:
  pid_t pid_ = -1;
};

preflight::DeploymentFacts OnDomain(uint32_t domain, bool has_simulator) {
  preflight::DeploymentFacts f;
  f.dds_configured = true;
  f.dds_interface = "lo";
  f.dds_domain = domain;
  f.dds_source = "the test";
  f.has_simulator = has_simulator;
  return f;
}

const Finding& Find(const preflight::Findings& all, const std::string& check) {
  for (const auto& f : all)
    if (f.check == check) return f;
  static const Finding none;
  ADD_FAILURE() << "no finding " << check;
  return none;
}

TEST(CheckConfig, ABrokenDeploymentFileIsACriticalProblemNamingFileKeyAndTheFix) {
  const std::string path = "/tmp/locomanip_check_broken_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << "stack: main\nmode: sideways\nprocesses: []\n";
  CheckOptions o;
  o.config_path = path;
  o.dds = false;
  const preflight::Findings all = RunAllChecks(o);
  std::remove(path.c_str());
  const Finding& c = Find(all, "config");
  EXPECT_EQ(c.status, Status::kProblem);
  EXPECT_TRUE(c.critical);
  EXPECT_TRUE(Has(c.detail, path)) << c.detail;
  EXPECT_TRUE(Has(c.detail, "mode")) << c.detail;
  EXPECT_TRUE(Has(c.detail, "sideways")) << c.detail;
  EXPECT_TRUE(Has(c.fix, "correct " + path)) << c.fix;
  EXPECT_EQ(Find(all, "shm").status, Status::kCannotCheck) << "checks that need the deployment cannot run";
  EXPECT_NE(Find(all, "clock.sync").status, Status::kCannotCheck) << "the clock needs no deployment";
  EXPECT_EQ(ExitCode(all), 1);
}

TEST(CheckDdsDomain, ASecondLowCmdPublisherIsACriticalProblemNamingItAndTheRobotIsFound) {
  Echo robot({"--domain", "229", "--mode", "echo", "--seconds", "60"});
  Echo commander({"--domain", "229", "--mode", "commander", "--seconds", "60"});
  // Returns as soon as both are seen; the bound is for a loaded machine.
  const preflight::Findings f = CheckDdsDomain(OnDomain(229, false), true, 20s);
  ASSERT_EQ(f.size(), 2u);
  const Finding& writers = Find(f, "dds.lowcmd_writers");
  EXPECT_EQ(writers.status, Status::kProblem) << writers.detail;
  EXPECT_TRUE(Has(writers.detail, "another LowCmd publisher on domain 229: sport mode still on?"))
      << writers.detail;
  EXPECT_TRUE(Has(writers.detail, "go2_dds_echo")) << "the writer's process is named: " << writers.detail;
  EXPECT_TRUE(Has(writers.fix, "sport mode")) << writers.fix;
  const Finding& state = Find(f, "dds.lowstate");
  EXPECT_EQ(state.status, Status::kOk) << state.detail;
  preflight::Findings weighed = f;
  preflight::ApplyMode(&weighed, false);
  EXPECT_TRUE(Find(weighed, "dds.lowcmd_writers").critical) << "a second commander is critical in every mode";
}

TEST(CheckDdsDomain, NoRobotOnTheDomainIsAProblemUnlessTheDeploymentBringsItsSimulator) {
  const preflight::Findings robot = CheckDdsDomain(OnDomain(227, false), true, 500ms);
  const Finding& state = Find(robot, "dds.lowstate");
  EXPECT_EQ(state.status, Status::kProblem);
  EXPECT_TRUE(Has(state.detail, "no rt/lowstate writer on domain 227 on lo within 500 ms")) << state.detail;
  EXPECT_TRUE(Has(state.fix, "192.168.123.161")) << state.fix;
  EXPECT_EQ(Find(robot, "dds.lowcmd_writers").status, Status::kOk);
  EXPECT_EQ(Find(CheckDdsDomain(OnDomain(227, true), true, 100ms), "dds.lowstate").status,
            Status::kNotApplicable);
  EXPECT_EQ(Find(CheckDdsDomain(OnDomain(227, true), false, 100ms), "dds.lowstate").status,
            Status::kCannotCheck);
}

TEST(CheckReport, ExitCodeIsOneOnAProblemTwoWhenOnlyUnknownsAndZeroOtherwise) {
  const auto with = [](std::vector<Status> statuses) {
    preflight::Findings f;
    for (Status s : statuses) f.push_back({"x", s, false, "d", ""});
    return ExitCode(f);
  };
  EXPECT_EQ(with({Status::kOk, Status::kWarning, Status::kNotApplicable}), 0);
  EXPECT_EQ(with({Status::kOk, Status::kCannotCheck}), 2);
  EXPECT_EQ(with({Status::kCannotCheck, Status::kProblem}), 1);
  record::Json v;
  std::string error;
  ASSERT_TRUE(
      record::ParseJson(FindingsToJson({{"shm", Status::kProblem, true, "a \"b\"", "c"}}), &v, &error))
      << error;
  EXPECT_FALSE(v.at("ok").get<bool>());
  EXPECT_EQ(v.at("exit_code"), 1);
  EXPECT_EQ(v.at("findings").at(0).at("detail"), "a \"b\"");
}

// The command end to end on the simulation deployment, on a domain of the test's own. On this VM some
// findings are warnings (no clock synchroniser) and others may be problems: the exit code must agree with the
// findings, whatever they are.
TEST(CheckCommand, JsonOnSimYamlFollowsTheSchemaAndTheExitCodeAgreesWithTheFindings) {
  const std::string cmd = std::string(std::getenv("LOCOMANIP_BIN_DIR")) +
                          "/locomanip check --json --config " + std::getenv("LOCOMANIP_SOURCE_DIR") +
                          "/config/sim.yaml --var dds_domain=228";
  const test::CommandResult r = test::RunShell(cmd, true);
  record::Json v;
  std::string error;
  ASSERT_TRUE(record::ParseJson(r.output, &v, &error)) << error << "\n" << r.output;
  ASSERT_TRUE(v.is_object());
  ASSERT_EQ(v.size(), 3u) << r.output;
  ASSERT_TRUE(v.contains("ok") && v.contains("exit_code") && v.contains("findings")) << r.output;
  EXPECT_EQ(v.at("exit_code"), r.exit_code);
  EXPECT_EQ(v.at("ok").get<bool>(), r.exit_code == 0);
  const std::set<std::string> statuses{"ok", "warning", "problem", "cannot_check", "not_applicable"};
  std::set<std::string> checks;
  bool problem = false, unknown = false;
  for (const auto& f : v.at("findings")) {
    ASSERT_EQ(f.size(), 5u) << r.output;
    const std::string check = f.at("check").get<std::string>(), status = f.at("status").get<std::string>();
    checks.insert(check);
    EXPECT_TRUE(statuses.count(status)) << check << ": " << status;
    ASSERT_TRUE(f.at("critical").is_boolean());
    EXPECT_FALSE(f.at("detail").get<std::string>().empty()) << check;
    if (f.at("critical").get<bool>()) EXPECT_EQ(status, "problem") << check;
    if (status == "problem" || status == "warning")
      EXPECT_FALSE(f.at("fix").get<std::string>().empty()) << check;
    problem |= status == "problem";
    unknown |= status == "cannot_check";
  }
  EXPECT_EQ(r.exit_code, problem ? 1 : unknown ? 2 : 0) << r.output;
  EXPECT_EQ(checks,
            (std::set<std::string>{"config", "config.processes", "rt.rtprio", "rt.memlock", "cpu.online",
                                   "cpu.isolated", "cpu.governor", "dds.interface", "can.interface",
                                   "clock.sync", "shm", "dds.lowstate", "dds.lowcmd_writers"}));

  // The table: the same verdict, a row per finding.
  const std::string table_cmd = cmd.substr(0, cmd.find(" --json")) + cmd.substr(cmd.find(" --json") + 7);
  const test::CommandResult t = test::RunShell(table_cmd);
  EXPECT_EQ(t.exit_code, r.exit_code) << t.output;
  EXPECT_TRUE(Has(t.output, "shm")) << t.output;
  EXPECT_TRUE(Has(t.output, "(exit " + std::to_string(r.exit_code) + ")")) << t.output;
}

TEST(CheckCommand, ABadConfigExitsOneAndBadArgumentsTwo) {
  const std::string bin = std::string(std::getenv("LOCOMANIP_BIN_DIR")) + "/locomanip check";
  const test::CommandResult missing = test::RunShell(bin + " --no-dds --config /nonexistent/deploy.yaml");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_TRUE(Has(missing.output, "/nonexistent/deploy.yaml")) << missing.output;
  EXPECT_EQ(test::RunShell(bin + " --no-such-option").exit_code, 2);
  EXPECT_EQ(test::RunShell(bin + " --var novalue").exit_code, 2);
}

}  // namespace
}  // namespace locomanip::tools
