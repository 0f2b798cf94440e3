// What a deployment asks of the machine, gathered once from its configuration for the preflight checks: the
// real-time settings of the supervisor and every process, the DDS link of the Go2 driver, the arm's CAN link,
// and the preflight variables a deployment may declare (daemon/preflight/README.md):
//   dds_interface, dds_domain   the Go2 link when no process is a locomanip-go2-driver (robot.yaml before its
//                               processes are listed); the driver's own --interface / --domain win otherwise
//   robot_subnet                e.g. 192.168.123.0/24: the DDS interface must carry an address in it
//   can_interface               the arm's SocketCAN interface when no locomanip-kinova-driver is listed
//   require_isolated_cpus       "true": a pinned CPU outside /sys/devices/system/cpu/isolated is a problem
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::preflight {

struct DeploymentFacts {
  bool production = false;
  std::string source_path;
  std::string stack;
  std::size_t process_count = 0;
  // Real-time: the highest SCHED_FIFO priority asked for and who asks for it ("supervisor", process names).
  int max_fifo_priority = 0;
  std::string max_fifo_owner;
  std::vector<std::string> lock_memory_owners;
  std::map<int, std::vector<std::string>> pinned_cpus;  // CPU → who pins it
  bool require_isolated_cpus = false;
  // The Go2 DDS link. `dds_configured` is false when neither a go2-driver nor the variables name it.
  bool dds_configured = false;
  std::string dds_interface;  // "" = Cyclone chooses
  uint32_t dds_domain = 0;
  std::string dds_source;      // where the values come from, for the findings' text
  std::string robot_subnet;    // "" = no subnet requirement
  // A process plays the robot (locomanip-sim): rt/lowstate exists only once the stack runs.
  bool has_simulator = false;
  // The arm's link: "socketcan" with an interface, "datagram" (the stand-in), or "" when nothing names it.
  std::string can_transport;
  std::string can_interface;
  std::string can_source;
};

// Throws nothing: values it cannot read (a --domain that is not a number) are left at their defaults and
// reported by the check that uses them.
DeploymentFacts GatherFacts(const daemon::DeploymentConfig& config);

}  // namespace locomanip::preflight
