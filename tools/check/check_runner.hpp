// Every check of `locomanip check`, in order: the deployment file, its processes' command lines, the local
// checks the supervisor also runs (daemon/preflight/startup_checks.hpp), then the DDS domain
// (dds_domain_check.hpp). When the file does not load, the checks that need it are listed as cannot_check and
// only the clock is looked at.
#pragma once

#include <chrono>
#include <string>

#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"
#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::tools {

struct CheckOptions {
  std::string config_path;
  daemon::VariableOverrides overrides;
  std::string stack;  // "" = the deployment's
  bool dds = true;    // join the DDS domain (takes `dds_wait`)
  // Where the deployment's relative executables are (the supervisor's directory): each process is started
  // with
  // --check-args (process_args_check.hpp). "" skips that check (not_applicable).
  std::string bin_dir;
  std::chrono::milliseconds dds_wait{1000};
  preflight::Environment env = preflight::Environment::Real();
};

preflight::Findings RunAllChecks(const CheckOptions& options);

}  // namespace locomanip::tools
