// The DDS network interface of the Go2 link ("dds.interface"): present, administratively up, with carrier,
// and, when the deployment declares robot_subnet, carrying an IPv4 address in it (the robot is
// 192.168.123.161 and the onboard computer 192.168.123.99/24: the README of unitreerobotics/unitree_ros2 for
// the host, a third-party thread, walk-these-ways-go2#12, for the robot; docs/robot.md). Cyclone DDS only
// talks on the interface it is given, so a wrong one is a silent link loss, not an error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/environment.hpp"
#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

struct Ipv4Subnet {
  uint32_t network = 0;  // host byte order, host bits cleared
  int prefix = 0;
  bool Contains(uint32_t address) const noexcept;
};
// "192.168.123.0/24"; nullopt when malformed.
std::optional<Ipv4Subnet> ParseSubnet(const std::string& text);
std::string FormatIpv4(uint32_t address);

Finding CheckDdsInterface(const DeploymentFacts& facts, const Environment& env);

}  // namespace locomanip::preflight
