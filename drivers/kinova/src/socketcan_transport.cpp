// SocketCAN raw socket: socket(PF_CAN, SOCK_RAW, CAN_RAW) → ioctl(SIOCGIFINDEX) → setsockopt(filters, error
// mask) → bind(sockaddr_can). Non-blocking; Receive waits with ppoll.
#include "drivers/kinova/socketcan_transport.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "drivers/kinova/protocol.hpp"
#include "drivers/kinova/src/transport_internal.hpp"

namespace locomanip::kinova {
namespace {

[[noreturn]] void ThrowErrno(int err, const std::string& what, const std::string& interface) {
  throw std::system_error(err, std::generic_category(),
                          "SocketCanTransport: " + what + " for interface '" + interface + "' failed");
}

std::vector<can_filter> FiltersFor(Direction direction) {
  std::vector<can_filter> filters;
  for (unsigned code = 0; code < 64; ++code) {
    const FunctionInfo info = Info(static_cast<Function>(code));
    if (!info.known || info.direction != direction) continue;
    // Match the 6 function bits of a standard (non-RTR, non-extended) frame; any address.
    can_filter f{};
    f.can_id = code << kFunctionShift;
    f.can_mask = (0x3Fu << kFunctionShift) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    filters.push_back(f);
  }
  return filters;
}

}  // namespace

std::vector<can_filter> MasterReceiveFilters() {
  return FiltersFor(Direction::kToMaster);
}
std::vector<can_filter> DeviceReceiveFilters() {
  return FiltersFor(Direction::kToDevice);
}

SocketCanTransport SocketCanTransport::Open(const SocketCanConfig& config) {
  const std::string& name = config.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    throw std::system_error(EINVAL, std::generic_category(),
                            "SocketCanTransport: interface name '" + name + "' must have 1.." +
                                std::to_string(IFNAMSIZ - 1) + " characters");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) ThrowErrno(errno, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", name);
  // From here on the socket belongs to `t`, whose destructor closes it if a later step throws.
  SocketCanTransport t(fd, 0);

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) ThrowErrno(errno, "ioctl(SIOCGIFINDEX)", name);
  t.ifindex_ = ifr.ifr_ifindex;

  if (!config.filters.empty()) {
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, config.filters.data(),
                     static_cast<socklen_t>(config.filters.size() * sizeof(can_filter))) < 0)
      ThrowErrno(errno, "setsockopt(CAN_RAW_FILTER)", name);
  }
  if (config.receive_error_frames) {
    const can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                CAN_ERR_RESTARTED | CAN_ERR_ACK | CAN_ERR_PROT;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask)) < 0)
      ThrowErrno(errno, "setsockopt(CAN_RAW_ERR_FILTER)", name);
  }
  if (config.receive_buffer_bytes > 0) {
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &config.receive_buffer_bytes, sizeof(int)) < 0)
      ThrowErrno(errno, "setsockopt(SO_RCVBUF)", name);
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = t.ifindex_;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) ThrowErrno(errno, "bind", name);
  return t;
}

SocketCanTransport::SocketCanTransport(SocketCanTransport&& other) noexcept
    : fd_(other.fd_), ifindex_(other.ifindex_), counters_(other.counters_) {
  other.fd_ = -1;
}

SocketCanTransport& SocketCanTransport::operator=(SocketCanTransport&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    ifindex_ = other.ifindex_;
    counters_ = other.counters_;
    other.fd_ = -1;
  }
  return *this;
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

TransportStatus SocketCanTransport::Send(const can_frame& frame) noexcept {
  const ssize_t n = ::write(fd_, &frame, sizeof(frame));
  if (n == static_cast<ssize_t>(sizeof(frame))) {
    ++counters_.sent;
    return TransportStatus::kOk;
  }
  counters_.last_errno = n < 0 ? errno : EIO;
  // ENOBUFS is what a full CAN transmit queue returns (the default qdisc drops rather than blocks).
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++counters_.send_would_block;
    return TransportStatus::kWouldBlock;
  }
  ++counters_.send_errors;
  return TransportStatus::kError;
}

TransportStatus SocketCanTransport::Receive(can_frame* frame, std::chrono::nanoseconds timeout) noexcept {
  return internal::ReceiveFrame(fd_, timeout, sizeof(*frame), counters_,
                                [&]() noexcept { return ::read(fd_, frame, sizeof(*frame)); });
}

}  // namespace locomanip::kinova
