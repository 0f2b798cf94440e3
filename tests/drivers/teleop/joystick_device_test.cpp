// The joystick device reader against a STAND-IN device: a FIFO the test writes real struct js_event bytes
// into, in place of /dev/input/js0 (no pad on a build machine). Claims: events (INIT included) arrive in the
// state; a short read is counted and its fragment dropped without losing the stream; malformed events are
// counted; the writer going away is a loss (state released → zero velocity through the mapping) and the
// device is reopened when it returns. The test holds its end O_RDWR so that its writes never meet a FIFO
// without a reader (no SIGPIPE) and so that only closing it ends the stream. Waits are for conditions
// (bounded by a generous deadline), never for a time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/joystick.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>

#include "drivers/teleop/joystick_device.hpp"
#include "drivers/teleop/joystick_mapping.hpp"

namespace locomanip::teleop {
namespace {

class StandInFifo {
 public:
  StandInFifo() {
    path_ = "/tmp/locomanip_teleop_js_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    ::unlink(path_.c_str());
    EXPECT_EQ(::mkfifo(path_.c_str(), 0600), 0);
  }
  ~StandInFifo() {
    Close();
    ::unlink(path_.c_str());
  }
  void Open() { fd_ = ::open(path_.c_str(), O_RDWR | O_NONBLOCK); }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void Write(const void* p, std::size_t n) { ASSERT_EQ(::write(fd_, p, n), static_cast<ssize_t>(n)); }
  void Event(uint8_t type, uint8_t number, int16_t value) {
    js_event e{};
    e.time = 42;
    e.type = type;
    e.number = number;
    e.value = value;
    Write(&e, sizeof(e));
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// Polls until `done` holds; false after 20 s (a hang, not a timing claim).
bool PollUntil(JoystickDevice& dev, JoystickState& js, const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    dev.Poll(&js);
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

JoystickMapping Ds4() {
  return JoystickMapping::Load(std::string(std::getenv("LOCOMANIP_SOURCE_DIR")) + "/config/teleop/ds4.yaml");
}

TEST(TeleopJoystickDevice, StandInFifoDeliversRealJsEventBytesIncludingInitState) {
  StandInFifo fifo;
  fifo.Open();
  // What joydev sends on open: the current state flagged INIT (R1 held, left stick pushed up).
  fifo.Event(JS_EVENT_BUTTON | JS_EVENT_INIT, 5, 1);
  fifo.Event(JS_EVENT_AXIS | JS_EVENT_INIT, 1, -32767);
  JoystickDevice dev(fifo.path(), 10);
  JoystickState js;
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().events == 2; }));
  EXPECT_TRUE(dev.connected());
  EXPECT_EQ(dev.counters().connects, 1u);
  EXPECT_TRUE(js.button(5));
  EXPECT_EQ(js.presses(5), 0u);
  JoystickTeleop teleop(Ds4());
  EXPECT_DOUBLE_EQ(teleop.Update(js, 0.02).velocity[0], 0.5);
  EXPECT_EQ(teleop.selected_joint(), 0);  // the INIT press did not select a joint
  // Live events: release and press R1, right stick left.
  fifo.Event(JS_EVENT_BUTTON, 5, 0);
  fifo.Event(JS_EVENT_BUTTON, 5, 1);
  fifo.Event(JS_EVENT_AXIS, 3, -32767);
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().events == 5; }));
  const TeleopCommand c = teleop.Update(js, 0.02);
  EXPECT_EQ(teleop.selected_joint(), 1);
  EXPECT_DOUBLE_EQ(c.yaw_rate, 0.8);
  EXPECT_EQ(dev.counters().malformed, 0u);
  EXPECT_EQ(dev.counters().short_reads, 0u);
}

TEST(TeleopJoystickDevice, StandInFifoShortReadAndMalformedEventsAreCountedAndDropped) {
  StandInFifo fifo;
  fifo.Open();
  JoystickDevice dev(fifo.path(), 10);
  JoystickState js;
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.connected(); }));
  // 5 bytes of an event: a short read, dropped.
  js_event e{};
  e.type = JS_EVENT_AXIS;
  e.number = 0;
  e.value = 30000;
  fifo.Write(&e, 5);
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().short_reads == 1; }));
  EXPECT_EQ(dev.counters().events, 0u);
  EXPECT_EQ(js.axis(0), 0);
  // A bad type and a button value of 7: refused. Then a good event: the stream is still aligned.
  fifo.Event(0x40, 0, 1);
  fifo.Event(JS_EVENT_BUTTON, 2, 7);
  fifo.Event(JS_EVENT_AXIS, 0, -32767);
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().events == 1; }));
  EXPECT_EQ(dev.counters().malformed, 2u);
  EXPECT_FALSE(js.button(2));
  EXPECT_EQ(js.axis(0), -32767);
  EXPECT_TRUE(dev.connected());
}

TEST(TeleopJoystickDevice, StandInFifoLossStopsTheBaseAndTheDeviceIsReopened) {
  StandInFifo fifo;
  fifo.Open();
  fifo.Event(JS_EVENT_AXIS, 1, -32767);  // full forward
  JoystickDevice dev(fifo.path(), 10);
  JoystickState js;
  JoystickTeleop teleop(Ds4());
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().events == 1; }));
  EXPECT_DOUBLE_EQ(teleop.Update(js, 0.02).velocity[0], 0.5);
  // The writer goes away (a pad unplugged): loss, state released, zero velocity.
  fifo.Close();
  ASSERT_TRUE(PollUntil(dev, js, [&] { return !dev.connected(); }));
  EXPECT_EQ(dev.counters().losses, 1u);
  EXPECT_EQ(js.axis(1), 0);
  EXPECT_EQ(teleop.Update(js, 0.02).velocity[0], 0.0);
  // Polling while nobody writes stays disconnected without counting more losses (a FIFO without writer is "no
  // device yet", retried quietly).
  for (int k = 0; k < 50; ++k) {
    dev.Poll(&js);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(dev.counters().losses, 1u);
  // It comes back: reopened, events flow again.
  fifo.Open();
  fifo.Event(JS_EVENT_AXIS | JS_EVENT_INIT, 1, -32767);
  ASSERT_TRUE(PollUntil(dev, js, [&] { return dev.counters().events == 2; }));
  EXPECT_TRUE(dev.connected());
  EXPECT_EQ(dev.counters().connects, 2u);
  EXPECT_DOUBLE_EQ(teleop.Update(js, 0.02).velocity[0], 0.5);
}

TEST(TeleopJoystickDevice, AbsentDeviceIsNotConnectedAndPollNeverBlocks) {
  JoystickDevice dev("/nonexistent/js0", 10);
  JoystickState js;
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(dev.Poll(&js));
  EXPECT_EQ(dev.counters().connects, 0u);
  EXPECT_EQ(dev.counters().losses, 0u);
}

}  // namespace
}  // namespace locomanip::teleop
