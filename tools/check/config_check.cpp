#include "tools/check/config_check.hpp"

#include "config/loader/config_node.hpp"

namespace locomanip::tools {

LoadedDeployment CheckDeploymentConfig(const std::string& path, const daemon::VariableOverrides& overrides) {
  LoadedDeployment out;
  out.finding.check = "config";
  try {
    out.config = daemon::LoadDeploymentConfig(path, overrides);
  } catch (const config::ConfigError& e) {
    out.finding.status = preflight::Status::kProblem;
    out.finding.detail = e.what();
    out.finding.fix = "correct " + path +
                      " where the message points (daemon/README.md and the comments of config/sim.yaml and "
                      "config/robot.yaml describe the keys), or pass the intended file with --config";
    return out;
  }
  const daemon::DeploymentConfig& c = *out.config;
  out.finding.detail = path + ": " +
                       (c.mode == daemon::DeploymentMode::kProduction ? "production" : "simulation") + ", " +
                       daemon::ToString(c.clock) + " clock, stack " + c.stack + ", " +
                       std::to_string(c.processes.size()) + " processes";
  return out;
}

}  // namespace locomanip::tools
