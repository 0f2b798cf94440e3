// `locomanip`: the one command users type. Git-style: built-in subcommands (health, arm, disarm, damp, clear,
// run, check) are handled here; any other `locomanip NAME ARGS...` executes the sibling program
// `locomanip-NAME ARGS...` (supervisor, sim, bench, record, replay, ...), so heavy dependencies stay out of
// this binary.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "locomanip/version.hpp"
#include "tools/cli/commands.hpp"

namespace {

void Usage(FILE* out) {
  std::fprintf(
      out,
      "usage: locomanip <command> [args]\n\n"
      "stack control\n"
      "  supervisor --config FILE   run the supervisor (daemon) in the foreground\n"
      "  run [--config FILE] ...    one-shot: bring up the stack, run for --duration, summarise, stop\n"
      "  health [--json] [--watch]  per-process health and the safety mode (exit 0 healthy, 1 not, 2 none)\n"
      "  arm | disarm               enable / disable the controllers (STANDBY <-> ARMED)\n"
      "  damp [--now]               stop: settle (lower the legs), then damp; --now: damp at once\n"
      "  clear                      clear a latched fault once its cause is gone\n"
      "  check [--config FILE]      preflight: RT limits, CPUs, DDS/CAN links, clock, shm, config\n"
      "                             (--json; exit 0 ok, 1 problems, 2 cannot check)\n\n"
      "other programs (locomanip-<name>)\n"
      "  sim, teleop, nmpc, wbc, estimator       the stack's processes (run by the supervisor)\n"
      "  record, replay, log                     MCAP recording, hardware-in-loop replay, log info/export\n"
      "  plot DIR                                plots of a run (velocity.png, trajectory.png, "
      "arm_tracking.png)\n"
      "  clock, ...                              see `locomanip <name> --help`\n"
      "  bench <ipc|sim|nmpc|wbc|qp|estimator|terrain|robustness|faults|json-codec|rt>\n"
      "                                          benchmarks and campaigns (locomanip-bench-<name>)\n\n"
      "  --version                  print the version and git revision\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace locomanip;
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    Usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  if (cmd == "--version" || cmd == "version") {
    std::printf("locomanip %s (git %s)\n", kVersion, kGitRevision);
    return 0;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "health") return tools::HealthCommand(args);
  if (cmd == "arm" || cmd == "disarm" || cmd == "damp" || cmd == "clear") return tools::OperatorCommand(cmd, args);
  if (cmd == "run") return tools::RunCommand(args);
  if (cmd == "check") return tools::CheckCommand(args);

  // `locomanip bench NAME ...` runs locomanip-bench-NAME (ipc, sim, nmpc, wbc, qp, terrain, robustness,
  // json-codec, faults, rt).
  std::string name = cmd;
  int first_arg = 2;
  if (cmd == "bench") {
    if (argc < 3) {
      std::fprintf(stderr,
                   "usage: locomanip bench "
                   "<ipc|sim|nmpc|wbc|qp|estimator|terrain|robustness|faults|json-codec|rt> [args]\n");
      return 2;
    }
    name = "bench-" + std::string(argv[2]);
    first_arg = 3;
  }
  const std::string program = tools::SelfDirectory() + "/locomanip-" + name;
  if (::access(program.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "locomanip: unknown command '%s' (no %s)\n\n", cmd.c_str(), program.c_str());
    Usage(stderr);
    return 2;
  }
  std::vector<char*> child_argv;
  child_argv.push_back(const_cast<char*>(program.c_str()));
  for (int i = first_arg; i < argc; ++i) child_argv.push_back(argv[i]);
  child_argv.push_back(nullptr);
  ::execv(program.c_str(), child_argv.data());
  std::perror(("locomanip: exec " + program).c_str());
  return 127;
}
