#include "drivers/teleop/joystick_device.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <initializer_list>

#include "daemon/runtime/log.hpp"

namespace locomanip::teleop {

JoystickDevice::JoystickDevice(std::string path, double reopen_interval_ms)
    : path_(std::move(path)), reopen_interval_ms_(reopen_interval_ms) {
  opener_ = std::thread([this] { OpenerLoop(); });
}

JoystickDevice::~JoystickDevice() {
  stop_.store(true, std::memory_order_release);
  if (opener_.joinable()) opener_.join();
  for (int fd : {fd_, offered_.exchange(-1), returned_.exchange(-1)}) {
    if (fd >= 0) ::close(fd);
  }
}

void JoystickDevice::OpenerLoop() {
  using namespace std::chrono;
  int last_errno = 0;
  auto next_attempt = steady_clock::now();
  while (!stop_.load(std::memory_order_acquire)) {
    const int dead = returned_.exchange(-1, std::memory_order_acq_rel);
    if (dead >= 0) ::close(dead);
    if (need_fd_.load(std::memory_order_acquire) && offered_.load(std::memory_order_acquire) < 0 &&
        steady_clock::now() >= next_attempt) {
      next_attempt = steady_clock::now() +
                     duration_cast<steady_clock::duration>(duration<double, std::milli>(reopen_interval_ms_));
      const int fd = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd >= 0) {
        last_errno = 0;
        need_fd_.store(false, std::memory_order_release);
        offered_.store(
            fd, std::memory_order_release);  // SYNC POINT: need_fd_ cleared before the loop can ask again
      } else if (errno != last_errno) {
        // Once per kind of failure, not once per attempt: an absent pad is the normal state at start-up.
        last_errno = errno;
        runtime::Log(ipc::LogLevel::kWarn, "cannot open joystick %s: %s (retrying every %.0f ms)",
                     path_.c_str(), std::strerror(errno), reopen_interval_ms_);
      }
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
}

void JoystickDevice::Drop(JoystickState* state, bool count_loss) noexcept {
  state->Release();
  if (count_loss) ++counters_.losses;
  returned_.store(fd_, std::memory_order_release);
  fd_ = -1;
  link_ = Link::kNone;
  need_fd_.store(true, std::memory_order_release);  // SYNC POINT: after the descriptor was handed back
}

bool JoystickDevice::Poll(JoystickState* state) noexcept {
  if (fd_ < 0) {
    // Only take a new descriptor once the helper has closed the previous one (returned_ empty), so that one
    // slot each way is enough.
    if (returned_.load(std::memory_order_acquire) >= 0) return false;
    fd_ = offered_.exchange(-1, std::memory_order_acq_rel);
    if (fd_ < 0) return false;
    link_ = Link::kPending;
  }
  for (int r = 0; r < kMaxReadsPerPoll; ++r) {
    const ssize_t n = ::read(fd_, buffer_, sizeof(buffer_));
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        if (link_ == Link::kPending) {
          link_ = Link::kConnected;
          ++counters_.connects;
        }
        break;
      }
      Drop(state, link_ == Link::kConnected);
      return false;
    }
    if (n == 0) {
      Drop(state, link_ == Link::kConnected);
      return false;
    }
    if (link_ == Link::kPending) {
      link_ = Link::kConnected;
      ++counters_.connects;
    }
    const std::size_t whole = static_cast<std::size_t>(n) / sizeof(js_event);
    if (static_cast<std::size_t>(n) % sizeof(js_event) != 0) ++counters_.short_reads;
    for (std::size_t i = 0; i < whole; ++i) {
      js_event e;
      std::memcpy(&e, buffer_ + i * sizeof(js_event), sizeof(js_event));
      if (state->Apply(e) == JsEventStatus::kApplied) {
        ++counters_.events;
      } else {
        ++counters_.malformed;
      }
    }
    if (static_cast<std::size_t>(n) < sizeof(buffer_)) break;  // drained
  }
  return connected();
}

}  // namespace locomanip::teleop
