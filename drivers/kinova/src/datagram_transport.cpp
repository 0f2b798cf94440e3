// Stand-in transport: AF_UNIX SOCK_DGRAM, one datagram = one 16-byte struct can_frame.
#include "drivers/kinova/datagram_transport.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "drivers/kinova/src/transport_internal.hpp"

namespace locomanip::kinova {
namespace {

[[noreturn]] void ThrowErrno(int err, const std::string& what) {
  throw std::system_error(err, std::generic_category(), "DatagramCanTransport: " + what);
}

sockaddr_un MakeAddress(const std::string& path, socklen_t* len, const char* role) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(a.sun_path)) {
    throw std::system_error(EINVAL, std::generic_category(),
                            std::string("DatagramCanTransport: ") + role + " path '" + path +
                                "' must have 1.." + std::to_string(sizeof(a.sun_path) - 1) + " characters");
  }
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  *len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() + 1);
  return a;
}

}  // namespace

DatagramCanConfig DatagramCanConfig::ForLink(std::string_view name, LinkEnd end, std::string_view dir) {
  const std::string base = std::string(dir) + "/locomanip-kinova-" + std::string(name);
  const std::string master = base + ".master.sock";
  const std::string device = base + ".device.sock";
  return end == LinkEnd::kMaster ? DatagramCanConfig{master, device} : DatagramCanConfig{device, master};
}

DatagramCanTransport DatagramCanTransport::Open(const DatagramCanConfig& config) {
  DatagramCanTransport t;
  socklen_t local_len = 0;
  const sockaddr_un local = MakeAddress(config.local_path, &local_len, "local");
  t.peer_ = MakeAddress(config.peer_path, &t.peer_len_, "peer");
  t.fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (t.fd_ < 0) ThrowErrno(errno, "socket(AF_UNIX, SOCK_DGRAM)");
  ::unlink(config.local_path.c_str());  // a stale file from a crashed run; ENOENT is the normal case
  if (::bind(t.fd_, reinterpret_cast<const sockaddr*>(&local), local_len) < 0)
    ThrowErrno(errno, "bind('" + config.local_path + "')");
  t.bound_path_ = config.local_path;
  t.ConnectPeer();  // fails harmlessly when the peer has not bound yet; Send retries
  return t;
}

std::pair<DatagramCanTransport, DatagramCanTransport> DatagramCanTransport::CreatePair() {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) < 0)
    ThrowErrno(errno, "socketpair(AF_UNIX, SOCK_DGRAM)");
  DatagramCanTransport a, b;
  a.fd_ = fds[0];
  b.fd_ = fds[1];
  a.connected_ = b.connected_ = true;
  a.pair_ = b.pair_ = true;
  return {std::move(a), std::move(b)};
}

DatagramCanTransport::DatagramCanTransport(DatagramCanTransport&& other) noexcept
    : fd_(other.fd_),
      connected_(other.connected_),
      pair_(other.pair_),
      peer_(other.peer_),
      peer_len_(other.peer_len_),
      bound_path_(std::move(other.bound_path_)),
      counters_(other.counters_) {
  other.fd_ = -1;
  other.bound_path_.clear();
}

DatagramCanTransport& DatagramCanTransport::operator=(DatagramCanTransport&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = other.fd_;
    connected_ = other.connected_;
    pair_ = other.pair_;
    peer_ = other.peer_;
    peer_len_ = other.peer_len_;
    bound_path_ = std::move(other.bound_path_);
    counters_ = other.counters_;
    other.fd_ = -1;
    other.bound_path_.clear();
  }
  return *this;
}

DatagramCanTransport::~DatagramCanTransport() {
  Close();
}

void DatagramCanTransport::Close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!bound_path_.empty()) ::unlink(bound_path_.c_str());
  bound_path_.clear();
}

bool DatagramCanTransport::ConnectPeer() noexcept {
  // connect() makes the peer the only source this socket receives from, and — the reason it matters — lifts
  // the kernel's max_dgram_qlen limit (default 10 datagrams) that applies to a receiver not connected back to
  // its sender; a 10-frame queue overflows on a single scheduling hiccup at 500 Hz.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&peer_), peer_len_) == 0) {
    connected_ = true;
    return true;
  }
  counters_.last_errno = errno;
  return false;
}

TransportStatus DatagramCanTransport::SendRawForTest(const void* bytes, std::size_t size) noexcept {
  if (!connected_ && !ConnectPeer()) {
    ++counters_.send_peer_unavailable;
    return TransportStatus::kPeerUnavailable;
  }
  const ssize_t n = ::send(fd_, bytes, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(size)) {
    ++counters_.sent;
    return TransportStatus::kOk;
  }
  counters_.last_errno = n < 0 ? errno : EIO;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++counters_.send_would_block;
    return TransportStatus::kWouldBlock;
  }
  // The peer closed (ECONNREFUSED), its path vanished (ENOENT), or a restarted peer is still connected to our
  // previous incarnation (EPERM): reconnect on the next Send.
  if (n < 0 && (errno == ECONNREFUSED || errno == ENOENT || errno == ENOTCONN || errno == EPERM)) {
    if (!pair_) connected_ = false;
    ++counters_.send_peer_unavailable;
    return TransportStatus::kPeerUnavailable;
  }
  ++counters_.send_errors;
  return TransportStatus::kError;
}

TransportStatus DatagramCanTransport::Send(const can_frame& frame) noexcept {
  return SendRawForTest(&frame, sizeof(frame));
}

TransportStatus DatagramCanTransport::Receive(can_frame* frame, std::chrono::nanoseconds timeout) noexcept {
  // One byte more than a frame, and MSG_TRUNC so that recv reports the datagram's real length: a datagram
  // that is not exactly 16 bytes is dropped as malformed instead of being half-read.
  alignas(can_frame) unsigned char buffer[sizeof(can_frame) + 1];
  return internal::ReceiveFrame(fd_, timeout, sizeof(can_frame), counters_, [&]() noexcept {
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), MSG_DONTWAIT | MSG_TRUNC);
    if (n == static_cast<ssize_t>(sizeof(can_frame))) std::memcpy(frame, buffer, sizeof(can_frame));
    return n;
  });
}

}  // namespace locomanip::kinova
