#include "daemon/preflight/network_check.hpp"

#include <arpa/inet.h>

namespace locomanip::preflight {
namespace {

uint32_t Mask(int prefix) {
  return prefix <= 0 ? 0u : prefix >= 32 ? ~0u : ~0u << (32 - prefix);
}

std::string Addresses(const NetInterface& i) {
  std::string out;
  for (const auto& a : i.ipv4)
    out += (out.empty() ? "" : ", ") + FormatIpv4(a.address) + "/" + std::to_string(a.prefix);
  return out.empty() ? "no IPv4 address" : out;
}

}  // namespace

bool Ipv4Subnet::Contains(uint32_t address) const noexcept {
  return (address & Mask(prefix)) == network;
}

std::optional<Ipv4Subnet> ParseSubnet(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  in_addr a{};
  if (::inet_pton(AF_INET, text.substr(0, slash).c_str(), &a) != 1) return std::nullopt;
  const std::string bits = text.substr(slash + 1);
  if (bits.empty() || bits.size() > 2 || bits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  Ipv4Subnet s;
  s.prefix = std::stoi(bits);
  if (s.prefix > 32) return std::nullopt;
  s.network = ntohl(a.s_addr) & Mask(s.prefix);
  return s;
}

std::string FormatIpv4(uint32_t address) {
  in_addr a{};
  a.s_addr = htonl(address);
  char buf[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a, buf, sizeof(buf));
  return buf;
}

Finding CheckDdsInterface(const DeploymentFacts& f, const Environment& env) {
  Finding r{"dds.interface"};
  if (!f.dds_configured) {
    r.status = Status::kNotApplicable;
    r.detail = "no Go2 DDS link in the deployment (no locomanip-go2-driver, no dds_interface variable)";
    return r;
  }
  const std::string where = " (from " + f.dds_source + ")";
  if (f.dds_interface.empty()) {
    r.status = Status::kWarning;
    r.detail = "no interface named" + where +
               ": Cyclone DDS picks one, on a machine with several NICs maybe not "
               "the one wired to the robot";
    r.fix = "name the NIC wired to the robot: the go2-driver's --interface, or the variable dds_interface";
    return r;
  }
  std::optional<Ipv4Subnet> subnet;
  if (!f.robot_subnet.empty() && !(subnet = ParseSubnet(f.robot_subnet))) {
    r.status = Status::kProblem;
    r.detail = "robot_subnet \"" + f.robot_subnet + "\" is not an IPv4 subnet";
    r.fix =
        "set the variable robot_subnet in " + f.source_path + " to the robot's subnet, e.g. 192.168.123.0/24";
    return r;
  }
  const std::vector<NetInterface> all = env.interfaces();
  const NetInterface* nic = nullptr;
  std::string names;
  for (const auto& i : all) {
    names += (names.empty() ? "" : ", ") + i.name;
    if (i.name == f.dds_interface) nic = &i;
  }
  if (nic == nullptr) {
    r.status = Status::kProblem;
    r.detail = "no network interface '" + f.dds_interface + "'" + where + "; this machine has: " + names;
    r.fix = "set the go2-driver's --interface (or the variable dds_interface) in " + f.source_path +
            " to the NIC wired to the robot; `ip -br addr` lists them";
    return r;
  }
  if (!nic->up || !nic->running) {
    r.status = Status::kProblem;
    r.detail = f.dds_interface +
               (nic->up ? " is up but has no carrier (cable unplugged, or the robot off?)" : " is down") +
               where;
    r.fix = nic->up ? "check the Ethernet cable to the robot and that the robot is powered; `ip link show " +
                          f.dds_interface + "` shows LOWER_UP once the link is there"
                    : "ip link set " + f.dds_interface + " up";
    return r;
  }
  if (!subnet) {
    r.detail = f.dds_interface + " is up, " + Addresses(*nic) + " (no robot_subnet required)" + where;
    return r;
  }
  for (const auto& a : nic->ipv4) {
    if (subnet->Contains(a.address)) {
      r.detail = f.dds_interface + " is up, " + FormatIpv4(a.address) + "/" + std::to_string(a.prefix) +
                 " in " + f.robot_subnet + where;
      return r;
    }
  }
  r.status = Status::kProblem;
  r.detail = f.dds_interface + " is up but carries " + Addresses(*nic) + ", none in the robot's subnet " +
             f.robot_subnet + where;
  // The documented host address on the robot's network is .99 (go2.md §1.10); in another subnet, any free
  // one.
  const std::string host = subnet->prefix <= 24 ? FormatIpv4(subnet->network | 99u) : "<a free address>";
  r.fix = "give it an address there: `ip addr add " + host + "/" + std::to_string(subnet->prefix) + " dev " +
          f.dds_interface +
          "` (persistently in /etc/network/interfaces or NetworkManager), or correct dds_interface "
          "/ robot_subnet in " +
          f.source_path;
  return r;
}

}  // namespace locomanip::preflight
