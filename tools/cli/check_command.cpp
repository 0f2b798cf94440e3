// `locomanip check`: the preflight of the robot's onboard computer (tools/check/README.md). The checks live
// in daemon/preflight/ and tools/check/; this parses the options and prints.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>

#include "tools/check/check_runner.hpp"
#include "tools/check/report.hpp"
#include "tools/cli/commands.hpp"

namespace locomanip::tools {

int CheckCommand(std::vector<std::string> args) {
  CLI::App app{
      "locomanip check: is this machine ready for the deployment? Real-time limits, CPUs, the DDS and CAN "
      "links, clock synchronisation, shared memory, the deployment file. Exit 0 ok, 1 problems, 2 cannot "
      "check"};
  CheckOptions options;
  options.config_path = FindDefaultConfig();
  options.bin_dir = SelfDirectory();
  std::vector<std::string> vars;
  bool json = false, no_dds = false;
  int dds_wait_ms = 1000;
  app.add_option("--config", options.config_path, "deployment YAML (default: " + options.config_path + ")");
  app.add_option("--var", vars,
                 "NAME=VALUE: override a variable declared in the config's variables: section");
  app.add_option("--stack", options.stack,
                 "override the config's stack name (the shared-memory probe's name)");
  app.add_flag("--json", json,
               "print one JSON object: {ok, exit_code, findings: [{check, status, critical, detail, fix}]}");
  app.add_option("--dds-wait-ms", dds_wait_ms,
                 "how long to listen on the DDS domain for rt/lowstate and rt/lowcmd writers")
      ->check(CLI::Range(0, 60000));
  app.add_option(
      "--bin-dir", options.bin_dir,
      "where the deployment's processes are (default: this program's directory, as the supervisor's)");
  app.add_flag("--no-dds", no_dds,
               "do not join the DDS domain (the checks the supervisor runs at start-up only)");
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  for (const auto& v : vars) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "locomanip check: --var %s: expected NAME=VALUE\n", v.c_str());
      return 2;
    }
    options.overrides[v.substr(0, eq)] = v.substr(eq + 1);
  }
  options.dds = !no_dds;
  options.dds_wait = std::chrono::milliseconds(dds_wait_ms);
  const preflight::Findings findings = RunAllChecks(options);
  std::printf("%s", json ? (FindingsToJson(findings) + "\n").c_str() : FindingsToTable(findings).c_str());
  return ExitCode(findings);
}

}  // namespace locomanip::tools
