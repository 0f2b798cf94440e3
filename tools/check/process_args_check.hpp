// The deployment's processes ("config.processes"): every process listed in the deployment is started with the
// exact command line the supervisor would give it (daemon/supervisor/process_command_line.hpp) plus
// `--check-args`, which parses and validates it and exits before the process opens anything
// (daemon/runtime/process_context.cpp). A misspelt option, a value out of range or a missing executable is then
// found before the robot is powered, not when the supervisor starts the stack and the process dies in a restart
// loop. A YAML file an argument names must exist too (the processes load them only after start-up).
//
// Safety: an executable is started with --check-args only if its --help lists that option, so a program that
// does not know it is never started for real.
#pragma once

#include <chrono>
#include <string>

#include "daemon/preflight/finding.hpp"
#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::tools {

// `bin_dir`: where the supervisor finds relative executables (its own directory; `locomanip check` passes its
// own, which is the same in a build tree and in an installation). `timeout`: per child run.
preflight::Finding CheckProcessArguments(const daemon::DeploymentConfig& config, const std::string& bin_dir,
                                         std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

}  // namespace locomanip::tools
