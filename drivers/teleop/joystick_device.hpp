// A Linux joystick device (/dev/input/jsN, or any stand-in that delivers js_event bytes: a FIFO, a pipe) read
// without blocking from the real-time loop, and reopened after it is lost.
//
// Threads: the loop owns the open descriptor and only ever calls non-blocking read(2) on it. Opening and
// closing (file-system I/O that can block for a while on a USB hub or a Bluetooth stack) happen on a helper
// thread: it offers a freshly opened descriptor through an atomic, and takes back the dead ones to close
// them. The loop never waits for it.
//
// Losses: read(2) failing with anything but EAGAIN/EINTR (ENODEV when the pad is unplugged or its Bluetooth
// link drops) or returning 0 (end of file: the writer of a FIFO/pipe stand-in went away; joydev never returns
// 0) ends the connection: the state is released (sticks centred, so the reference stops the base), the loss
// counted, the descriptor handed back and a new one requested. An end of file before any byte was ever read
// on a descriptor is not a loss but "no device yet" (a FIFO nobody writes to), retried quietly.
//
// Malformed input: joydev only returns whole js_events; a read whose length is not a multiple of
// sizeof(js_event) is a short read, counted, and its trailing fragment dropped (the next read starts on an
// event boundary again for any writer that writes whole events). Events that JoystickState refuses are
// counted and dropped.
#pragma once

#include <linux/joystick.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "drivers/teleop/joystick_state.hpp"

namespace locomanip::teleop {

struct JoystickCounters {
  uint64_t events = 0;       // events applied
  uint64_t malformed = 0;    // events refused by JoystickState (bad type, index, value)
  uint64_t short_reads = 0;  // reads that ended inside an event
  uint64_t losses = 0;       // connections lost
  uint64_t connects = 0;     // connections established (a descriptor that delivered data or would block)
};

class JoystickDevice {
 public:
  // Starts the helper thread, which tries to open `path` at once and then every `reopen_interval_ms` while no
  // device is connected.
  JoystickDevice(std::string path, double reopen_interval_ms);
  ~JoystickDevice();
  JoystickDevice(const JoystickDevice&) = delete;
  JoystickDevice& operator=(const JoystickDevice&) = delete;

  // Reads every pending event into *state (at most kMaxReadsPerPoll buffers, so a flood cannot stall the
  // loop). Returns connected(). @realtime: non-blocking read(2) only, no allocation.
  bool Poll(JoystickState* state) noexcept;

  bool connected() const noexcept { return link_ == Link::kConnected; }
  const JoystickCounters& counters() const noexcept { return counters_; }
  const std::string& path() const noexcept { return path_; }

 private:
  enum class Link : uint8_t { kNone, kPending, kConnected };
  static constexpr int kEventsPerRead = 64;
  static constexpr int kMaxReadsPerPoll = 8;

  void Drop(JoystickState* state, bool count_loss) noexcept;
  void OpenerLoop();

  std::string path_;
  double reopen_interval_ms_;
  int fd_ = -1;  // owned by the loop
  Link link_ = Link::kNone;
  JoystickCounters counters_;
  unsigned char buffer_[kEventsPerRead * sizeof(js_event)];

  std::atomic<int> offered_{-1};   // helper → loop: an open descriptor
  std::atomic<int> returned_{-1};  // loop → helper: a descriptor to close
  std::atomic<bool> need_fd_{true};
  std::atomic<bool> stop_{false};
  std::thread opener_;
};

}  // namespace locomanip::teleop
