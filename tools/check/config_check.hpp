// The deployment file ("config"): it loads with full validation (daemon::LoadDeploymentConfig, whose error
// names file, line, key path, value and expectation). Every other check reads what it asks for.
#pragma once

#include <optional>
#include <string>

#include "daemon/preflight/finding.hpp"
#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::tools {

struct LoadedDeployment {
  preflight::Finding finding;
  std::optional<daemon::DeploymentConfig> config;  // set when it loaded
};

LoadedDeployment CheckDeploymentConfig(const std::string& path, const daemon::VariableOverrides& overrides);

}  // namespace locomanip::tools
