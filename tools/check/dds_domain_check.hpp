// The Go2's DDS domain, on the deployment's interface and domain (drivers/go2/dds_link.hpp):
//   dds.lowstate        someone publishes rt/lowstate (a matched writer within `wait`): the robot, or a
//                       simulator, is there. Not applicable before the stack runs when the deployment brings
//                       its own simulator.
//   dds.lowcmd_writers  nobody else publishes rt/lowcmd (drivers/go2/foreign_writer_watch.hpp): the robot
//   obeys
//                       every writer, and on the Go2 the sport-mode service is one until released.
// Joins the domain with readers only (our participant commands nothing), for `wait` (1 s by default;
// discovery on a link takes milliseconds), so it is for `locomanip check`, not the supervisor's start-up.
#pragma once

#include <chrono>

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::tools {

// `interface_ready`: the dds.interface finding was no problem; otherwise nothing is joined (a wrong NIC would
// only multicast discovery where the robot is not) and both findings are cannot_check.
preflight::Findings CheckDdsDomain(const preflight::DeploymentFacts& facts, bool interface_ready,
                                   std::chrono::milliseconds wait);

}  // namespace locomanip::tools
