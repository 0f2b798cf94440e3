// Helpers shared by the transport implementations (not installed, not part of the API).
#pragma once

#include <sys/types.h>

#include <cerrno>
#include <chrono>

#include "drivers/kinova/transport.hpp"

namespace locomanip::kinova::internal {

// ppoll for POLLIN: 1 readable, 0 timeout (or EINTR), -errno on failure. Negative timeout waits indefinitely.
int WaitReadable(int fd, std::chrono::nanoseconds timeout) noexcept;

// The receive path both transports share: read one frame without blocking; if none is queued and timeout is
// not zero, wait for the socket to become readable and read once more. read_once() performs one read of one
// frame and returns what the call returned: the frame's size (a frame), another size ≥ 0 (malformed: counted
// and dropped), or < 0 with errno set. Counts into `counters`.
template <typename ReadOnce>
TransportStatus ReceiveFrame(int fd, std::chrono::nanoseconds timeout, ssize_t frame_size,
                             TransportCounters& counters, ReadOnce read_once) noexcept {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = read_once();
    if (n == frame_size) {
      ++counters.received;
      return TransportStatus::kOk;
    }
    if (n >= 0) {
      ++counters.receive_malformed;
      return TransportStatus::kMalformed;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      counters.last_errno = errno;
      ++counters.receive_errors;
      return TransportStatus::kError;
    }
    if (attempt == 1 || timeout.count() == 0) break;
    const int r = WaitReadable(fd, timeout);
    if (r < 0) {
      counters.last_errno = -r;
      ++counters.receive_errors;
      return TransportStatus::kError;
    }
    if (r == 0) break;
  }
  return TransportStatus::kNoFrame;
}

}  // namespace locomanip::kinova::internal
