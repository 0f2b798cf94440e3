// The arm's SocketCAN link ("can.interface"), when the deployment uses it (the Kinova driver's --transport
// socketcan, or the variable can_interface): the kernel has SocketCAN (socket(AF_CAN) works: not on the build
// VM, platform.md), and <sysfs>/class/net/<interface> exists, is a CAN device (type 280, ARPHRD_CAN) and is
// up. The stand-in datagram transport of the simulation deployments needs none of it: not applicable.
#pragma once

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

Finding CheckCanInterface(const DeploymentFacts& facts, const Environment& env);

}  // namespace locomanip::preflight
