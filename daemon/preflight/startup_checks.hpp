// The preflight checks that need neither DDS nor the robot: real-time limits, CPUs, the DDS and CAN
// interfaces, clock synchronisation and shared memory, weighed for the deployment's mode (criticality.hpp).
// Cheap (sysfs and procfs reads, getifaddrs, one probe segment: the whole `locomanip check --no-dds`, process
// start and YAML load included, takes 20-40 ms here), so the supervisor runs them at start-up and again on
// every arm request. `locomanip check` adds the configuration and the DDS domain (tools/check/).
#pragma once

#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"
#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::preflight {

Findings RunLocalChecks(const daemon::DeploymentConfig& config, const Environment& env = Environment::Real());

}  // namespace locomanip::preflight
