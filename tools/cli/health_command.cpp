#include <unistd.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "ipc/segment.hpp"
#include "tools/cli/commands.hpp"
#include "tools/common/stack_snapshot.hpp"

namespace locomanip::tools {

int HealthCommand(std::vector<std::string> args) {
  CLI::App app{
      "locomanip health: every process's rate, cycle times, misses, restarts, input ages, and the mode"};
  std::string stack = ipc::DefaultStackName();
  bool json = false, watch = false;
  double interval = 0.5;
  app.add_option("--stack", stack, "stack name (env LOCOMANIP_STACK, default main)");
  app.add_flag("--json", json, "print one JSON object: {stack, running, healthy, mode, processes[], ...}");
  app.add_flag("--watch", watch, "refresh in place until Ctrl-C");
  app.add_option("--interval", interval, "refresh interval for --watch, s")->check(CLI::PositiveNumber);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  runtime::InstallStopSignalHandlers();
  int code = 2;
  do {
    const StackSnapshot s = TakeSnapshot(stack);
    code = !s.running ? 2 : s.healthy ? 0 : 1;
    if (watch && !json) std::printf("\033[H\033[2J");
    if (json) {
      std::printf("%s\n", SnapshotToJson(s).c_str());
    } else {
      std::printf("%s", SnapshotToTable(s).c_str());
    }
    std::fflush(stdout);
    if (!watch) break;
    std::this_thread::sleep_for(std::chrono::duration<double>(interval));
  } while (!runtime::StopRequested().load());
  if (code == 2 && !json) std::fprintf(stderr, "locomanip health: no running stack '%s'\n", stack.c_str());
  return code;
}

}  // namespace locomanip::tools
