// The deployment's processes (tools/check/process_args_check.hpp): each is started with the supervisor's own
// command line plus --check-args. The shipped deployments pass; each kind of mistake is found and named; a
// program that does not know --check-args is never started with the deployment's arguments.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "daemon/supervisor/deployment_config.hpp"
#include "daemon/supervisor/process_command_line.hpp"
#include "shell_command.hpp"
#include "tools/check/process_args_check.hpp"

namespace locomanip::tools {
namespace {

using preflight::Status;

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string BinDir() { return std::getenv("LOCOMANIP_BIN_DIR"); }
std::string SourceDir() { return std::getenv("LOCOMANIP_SOURCE_DIR"); }

// A wall-clock deployment of one process, as YAML text, parsed as if it were `path`.
daemon::DeploymentConfig OneProcess(const std::string& executable, const std::string& args,
                                    const std::string& path = "/tmp/one.yaml") {
  return daemon::ParseDeploymentConfig("stack: checkargs\nmode: simulation\nclock: wall\nprocesses:\n  - name: p\n    executable: " +
                                           executable + "\n    rate_hz: 500\n    args: [" + args + "]\n",
                                       path);
}

TEST(ProcessArgsCheck, EveryProcessOfTheShippedDeploymentsAcceptsItsCommandLine) {
  for (const char* file : {"/config/sim.yaml", "/config/robot.yaml"}) {
    const auto config = daemon::LoadDeploymentConfig(SourceDir() + file);
    ASSERT_FALSE(config.processes.empty()) << file;
    const auto f = CheckProcessArguments(config, BinDir());
    EXPECT_EQ(f.check, "config.processes");
    EXPECT_EQ(f.status, Status::kOk) << file << ": " << f.detail;
    EXPECT_TRUE(Has(f.detail, std::to_string(config.processes.size()) + " processes")) << f.detail;
  }
  // The robot's bring-up variants of docs/robot.md as well.
  const auto stand = daemon::LoadDeploymentConfig(SourceDir() + "/config/robot.yaml",
                                                  {{"controller", "stand"}, {"teleop_source", "joystick"},
                                                   {"teleop_mapping", SourceDir() + "/config/teleop/ds4.yaml"}});
  const auto f = CheckProcessArguments(stand, BinDir());
  EXPECT_EQ(f.status, Status::kOk) << f.detail;
}

TEST(ProcessArgsCheck, ABadValueIsFoundAndNamedWithTheProcessAndTheProgramsMessage) {
  const auto f = CheckProcessArguments(OneProcess("locomanip-go2-driver", "\"--domain\", \"abc\""), BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "p: refuses its command line")) << f.detail;
  EXPECT_TRUE(Has(f.detail, "--domain")) << f.detail;  // CLI11's message names the option
  EXPECT_TRUE(Has(f.fix, "/tmp/one.yaml")) << f.fix;
}

TEST(ProcessArgsCheck, AMisspeltOptionIsFound) {
  const auto f = CheckProcessArguments(OneProcess("locomanip-estimator", "\"--gate\", \"trot\""), BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "--gate")) << f.detail;
}

TEST(ProcessArgsCheck, AMissingExecutableOrYamlFileIsFound) {
  auto f = CheckProcessArguments(OneProcess("locomanip-no-such-program", ""), BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "locomanip-no-such-program not found")) << f.detail;
  f = CheckProcessArguments(OneProcess("locomanip-estimator", "\"--nmpc-config\", \"/nonexistent/nmpc.yaml\""),
                            BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "/nonexistent/nmpc.yaml: no such file")) << f.detail;
}

TEST(ProcessArgsCheck, AProgramThatDoesNotKnowCheckArgsIsNeverStartedWithTheDeploymentsArguments) {
  // A stand-in program: its --help lists no --check-args; started any other way it leaves a marker file.
  char dir_template[] = "/tmp/checkargs-XXXXXX";
  ASSERT_NE(::mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template, program = dir + "/foreign", marker = dir + "/started";
  {
    std::ofstream out(program);
    out << "#!/bin/sh\nif [ \"$1\" = --help ]; then echo 'usage: foreign [--port N]'; exit 0; fi\ntouch " << marker
        << "\n";
  }
  ASSERT_EQ(::chmod(program.c_str(), 0755), 0);
  const auto f = CheckProcessArguments(OneProcess(program, "\"--port\", \"1\""), BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "lists no --check-args")) << f.detail;
  EXPECT_NE(::access(marker.c_str(), F_OK), 0) << "the program was started with the deployment's arguments";
  std::remove(program.c_str());
  ::rmdir(dir.c_str());
}

TEST(ProcessArgsCheck, ADeploymentWithoutProcessesIsAProblem) {
  const auto config = daemon::ParseDeploymentConfig("stack: x\nmode: simulation\nclock: wall\nprocesses: []\n", "/tmp/empty.yaml");
  const auto f = CheckProcessArguments(config, BinDir());
  EXPECT_EQ(f.status, Status::kProblem);
  EXPECT_TRUE(Has(f.detail, "lists no processes")) << f.detail;
}

// --check-args itself (daemon/runtime/process_context.cpp): accepted after a valid command line, and the
// process exits at once without opening anything; a bad value still fails with CLI11's message.
TEST(CheckArgsFlag, ExitsZeroAfterAValidCommandLineAndStillRefusesABadOne) {
  const std::string estimator = BinDir() + "/locomanip-estimator";
  auto r = test::RunShell(estimator + " --stack checkargs --clock lockstep --rank 1 --gait trot --check-args");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r.output, "arguments ok")) << r.output;
  // Lockstep and no clock master: a real start would wait for the clock; --check-args returns at once, and no
  // segment of stack "checkargs" was created.
  EXPECT_NE(::access("/dev/shm/locomanip.checkargs.health.estimator", F_OK), 0);
  r = test::RunShell(estimator + " --rank 9 --check-args");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r.output, "--rank")) << r.output;
}

// The supervisor and the check build the same command line.
TEST(ProcessCommandLine, StandardOptionsThenTheProcessesOwnArguments) {
  auto config = OneProcess("locomanip-estimator", "\"--gait\", \"trot\"");
  config.processes[0].rt.fifo_priority = 85;
  config.processes[0].rt.lock_memory = true;
  const auto argv = daemon::ProcessCommandLine(config, config.processes[0], "/opt/bin");
  const std::vector<std::string> expected{"/opt/bin/locomanip-estimator",
                                          "--stack", "checkargs", "--name", "p", "--clock", "wall", "--rate",
                                          "500", "--rank", "0", "--max-clock-skew-ms", "50", "--rt-fifo", "85",
                                          "--rt-lock-memory", "--gait", "trot"};
  EXPECT_EQ(argv, expected);
  EXPECT_EQ(daemon::ResolveProcessExecutable("/opt/bin", "/usr/bin/x"), "/usr/bin/x");
}

}  // namespace
}  // namespace locomanip::tools
