#include "daemon/preflight/can_check.hpp"

#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace locomanip::preflight {
namespace {

constexpr int kArphrdCan = 280;
constexpr unsigned kIffUp = 0x1;

// The bring-up commands of drivers/kinova/README.md (1 Mbit/s: PROTOCOL.md §1).
std::string BringUp(const std::string& can) {
  return "`ip link set " + can + " type can bitrate 1000000 && ip link set " + can + " up`";
}

}  // namespace

Finding CheckCanInterface(const DeploymentFacts& f, const Environment& env) {
  Finding r{"can.interface"};
  if (f.can_transport.empty()) {
    r.status = Status::kNotApplicable;
    r.detail = "no arm link in the deployment (no locomanip-kinova-driver, no can_interface variable)";
    return r;
  }
  if (f.can_transport != "socketcan") {
    r.status = Status::kNotApplicable;
    r.detail = "the arm link is the stand-in " + f.can_transport + " transport (" + f.can_source +
               "): no SocketCAN needed";
    return r;
  }
  const std::string& can = f.can_interface;
  const std::string where = " (from " + f.can_source + ")";
  if (const int err = env.can_socket_errno(); err != 0) {
    r.status = Status::kProblem;
    r.detail = "this kernel has no usable SocketCAN: socket(AF_CAN, SOCK_RAW, CAN_RAW) fails with " +
               std::string(std::strerror(err)) + ", so the arm's interface " + can + " cannot be opened" +
               where;
    r.fix =
        "run on a kernel with SocketCAN (CONFIG_CAN, CONFIG_CAN_RAW and the adapter's driver): `modprobe "
        "can_raw`, then " +
        BringUp(can) + " (drivers/kinova/README.md)";
    return r;
  }
  const std::string dir = env.sysfs_root + "/class/net/" + can;
  if (!std::filesystem::exists(dir)) {
    r.status = Status::kProblem;
    r.detail = "no network interface '" + can + "'" + where;
    r.fix = "connect the CAN adapter (its driver creates the interface), then " + BringUp(can) +
            "; or name the right one in the kinova-driver's --can-interface / the variable can_interface";
    return r;
  }
  std::string type, flags;
  if (!ReadTextFile(dir + "/type", &type) || !ReadTextFile(dir + "/flags", &flags)) {
    r.status = Status::kCannotCheck;
    r.detail = "cannot read " + dir + "/type or /flags";
    return r;
  }
  if (std::atoi(type.c_str()) != kArphrdCan) {
    r.status = Status::kProblem;
    r.detail = can + " is not a CAN interface (link type " + type + ", CAN is 280)" + where;
    r.fix =
        "name the CAN interface in the kinova-driver's --can-interface / the variable can_interface (`ip -br "
        "link` lists them)";
    return r;
  }
  if ((std::strtoul(flags.c_str(), nullptr, 16) & kIffUp) == 0) {
    r.status = Status::kProblem;
    r.detail = can + " is down" + where;
    r.fix = BringUp(can);
    return r;
  }
  r.detail = can + " is a CAN interface and up" + where;
  return r;
}

}  // namespace locomanip::preflight
