// The command line the supervisor gives each process of a deployment: the standard options every process takes
// (daemon/runtime/process_context.hpp: --stack --name --clock --rate --rank --max-clock-skew-ms --rt-*, and for the
// lockstep clock master its --lockstep-* options), then the process's own `args:`. One function, so that the
// supervisor and the deployment check (`locomanip check`, which starts each process with --check-args) build
// exactly the same command line.
//
// RT class: setup only.
#pragma once

#include <string>
#include <vector>

#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::daemon {

// The standard options of process `p` in deployment `config`, without the executable and without `p.args`.
std::vector<std::string> StandardProcessArgs(const DeploymentConfig& config, const ProcessConfig& p);

// The executable's path: absolute as written, otherwise in `bin_dir` (the supervisor's own directory).
std::string ResolveProcessExecutable(const std::string& bin_dir, const std::string& executable);

// argv of process `p`: the resolved executable, the standard options, then `p.args`.
std::vector<std::string> ProcessCommandLine(const DeploymentConfig& config, const ProcessConfig& p,
                                            const std::string& bin_dir);

}  // namespace locomanip::daemon
