// Claims about the transports. The stand-in (AF_UNIX datagram) transport carries the identical 16 can_frame
// bytes and drops malformed datagrams with a count; the SocketCAN transport is exercised where the kernel has
// AF_CAN and skipped with the reason where it does not (the build VM: platform.md "No SocketCAN in this
// kernel").
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "alloc_guard.hpp"
#include "drivers/kinova/codec.hpp"
#include "drivers/kinova/datagram_transport.hpp"
#include "drivers/kinova/socketcan_transport.hpp"

namespace locomanip::kinova {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

std::string UniqueLinkName(const char* test) {
  return std::string(test) + "-" + std::to_string(::getpid());
}

can_frame SampleFrame() {
  JointFeedback fb{1.25, -0.5, 3.0, 40.0, JointMode::kTorque, false, 2};
  can_frame f;
  EXPECT_EQ(EncodeJointFeedback(0x12, fb, &f), CodecStatus::kOk);
  // Fill the padding bytes too: the stand-in must carry all 16 bytes verbatim, not just id + payload.
  f.__pad = 0xA5;
  f.__res0 = 0x5A;
  f.len8_dlc = 0x00;
  return f;
}

TEST(KinovaTransport, StandInDatagramTransport_RoundTripCarriesIdenticalCanFrameBytes) {
  auto [a, b] = DatagramCanTransport::CreatePair();
  const can_frame sent = SampleFrame();
  ASSERT_EQ(a.Send(sent), TransportStatus::kOk);
  can_frame got;
  std::memset(&got, 0, sizeof(got));
  ASSERT_EQ(b.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  static_assert(sizeof(can_frame) == 16);
  EXPECT_EQ(std::memcmp(&sent, &got, sizeof(can_frame)), 0);
  EXPECT_EQ(a.counters().sent, 1u);
  EXPECT_EQ(b.counters().received, 1u);
}

TEST(KinovaTransport, StandInDatagramTransport_BoundPathLinkDeliversBothWays) {
  const std::string name = UniqueLinkName("bound");
  DatagramCanTransport master =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster));
  DatagramCanTransport device =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kDevice));
  const can_frame f = SampleFrame();
  ASSERT_EQ(master.Send(f), TransportStatus::kOk);
  ASSERT_EQ(device.Send(f), TransportStatus::kOk);
  can_frame got;
  ASSERT_EQ(device.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  EXPECT_EQ(std::memcmp(&f, &got, sizeof(f)), 0);
  ASSERT_EQ(master.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  EXPECT_EQ(std::memcmp(&f, &got, sizeof(f)), 0);
  EXPECT_EQ(DatagramCanConfig::ForLink(name, LinkEnd::kMaster).local_path,
            "/tmp/locomanip-kinova-" + name + ".master.sock");
}

TEST(KinovaTransport, StandInDatagramTransport_SendBeforeThePeerExistsReportsPeerUnavailable) {
  const std::string name = UniqueLinkName("nopeer");
  DatagramCanTransport master =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster));
  EXPECT_EQ(master.Send(SampleFrame()), TransportStatus::kPeerUnavailable);
  EXPECT_EQ(master.counters().send_peer_unavailable, 1u);
}

// A second master on the arm's link (issue #19 point 2; drivers/kinova/README.md, "A second master"): the
// stand-in is point to point, and the kernel refuses a datagram to a socket connected to another peer
// (EPERM), so the second master's frames never reach the device — there is nothing for the device to count —
// and the second master sees kPeerUnavailable; the first master and the device keep talking.
TEST(KinovaTransport, StandInDatagramTransport_ASecondMasterCannotReachADeviceConnectedToTheFirst) {
  const std::string name = UniqueLinkName("second");
  DatagramCanTransport first = DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster));
  DatagramCanTransport device =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kDevice));
  const can_frame f = SampleFrame();
  can_frame got;
  ASSERT_EQ(first.Send(f), TransportStatus::kOk);
  ASSERT_EQ(device.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  // The second master binds the same path (Open unlinks the first one's file) and sends.
  DatagramCanTransport second =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster));
  EXPECT_EQ(second.Send(f), TransportStatus::kPeerUnavailable);
  EXPECT_EQ(second.counters().last_errno, EPERM) << std::strerror(second.counters().last_errno);
  EXPECT_EQ(device.Receive(&got, milliseconds(50)), TransportStatus::kNoFrame)
      << "the second master got through";
  ASSERT_EQ(first.Send(f), TransportStatus::kOk);
  EXPECT_EQ(device.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  ASSERT_EQ(device.Send(f), TransportStatus::kOk);
  EXPECT_EQ(first.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  EXPECT_EQ(second.Receive(&got, milliseconds(0)), TransportStatus::kNoFrame);
}

TEST(KinovaTransport, StandInDatagramTransport_TruncatedAndOversizedDatagramsAreDroppedAndCounted) {
  auto [a, b] = DatagramCanTransport::CreatePair();
  const can_frame f = SampleFrame();
  unsigned char big[40] = {};
  std::memcpy(big, &f, sizeof(f));
  ASSERT_EQ(a.SendRawForTest(&f, 9), TransportStatus::kOk);    // truncated: id + dlc + 1 byte
  ASSERT_EQ(a.SendRawForTest(big, 17), TransportStatus::kOk);  // one byte too many
  ASSERT_EQ(a.SendRawForTest(big, 0), TransportStatus::kOk);   // empty datagram
  ASSERT_EQ(a.Send(f), TransportStatus::kOk);
  can_frame got;
  EXPECT_EQ(b.Receive(&got, milliseconds(100)), TransportStatus::kMalformed);
  EXPECT_EQ(b.Receive(&got, milliseconds(100)), TransportStatus::kMalformed);
  EXPECT_EQ(b.Receive(&got, milliseconds(100)), TransportStatus::kMalformed);
  ASSERT_EQ(b.Receive(&got, milliseconds(100)), TransportStatus::kOk);  // the stream recovers at once
  EXPECT_EQ(std::memcmp(&f, &got, sizeof(f)), 0);
  EXPECT_EQ(b.counters().receive_malformed, 3u);
  EXPECT_EQ(b.counters().received, 1u);
}

TEST(KinovaTransport, StandInDatagramTransport_ReceiveTimesOutWithNoFrame) {
  auto [a, b] = DatagramCanTransport::CreatePair();
  can_frame got;
  EXPECT_EQ(b.Receive(&got, nanoseconds(0)), TransportStatus::kNoFrame);
  EXPECT_EQ(b.Receive(&got, milliseconds(5)), TransportStatus::kNoFrame);
}

TEST(KinovaTransport, StandInDatagramTransport_SendAndReceiveDoNotAllocate) {
  const std::string name = UniqueLinkName("alloc");
  DatagramCanTransport master =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kMaster));
  DatagramCanTransport device =
      DatagramCanTransport::Open(DatagramCanConfig::ForLink(name, LinkEnd::kDevice));
  const can_frame f = SampleFrame();
  can_frame got;
  ASSERT_EQ(master.Send(f), TransportStatus::kOk);
  ASSERT_EQ(device.Receive(&got, milliseconds(100)), TransportStatus::kOk);
  locomanip::test::AllocationGuard guard;
  for (int i = 0; i < 100; ++i) {
    (void)master.Send(f);
    (void)device.Receive(&got, milliseconds(100));
  }
  (void)device.Receive(&got, nanoseconds(0));
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(device.counters().received, 101u);
}

TEST(KinovaTransport, StandInDatagramTransport_OverlongPathIsASetupErrorNamingThePath) {
  DatagramCanConfig c{std::string(200, 'x'), "/tmp/peer"};
  try {
    (void)DatagramCanTransport::Open(c);
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), EINVAL);
    EXPECT_NE(std::string(e.what()).find("local path"), std::string::npos) << e.what();
  }
}

// ---- SocketCAN ----

// Why SocketCAN cannot be exercised here, or "" if it can.
std::string SocketCanUnavailableReason() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    return std::string("this kernel has no SocketCAN: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed with ") +
           std::strerror(err) + (err == EAFNOSUPPORT ? " (EAFNOSUPPORT)" : "") +
           "; the stand-in datagram transport tests carry the same can_frame bytes";
  }
  ::close(fd);
  return "";
}

TEST(KinovaTransport, SocketCan_OpensAndBindsARealInterfaceWhenTheKernelHasAfCan) {
  const std::string reason = SocketCanUnavailableReason();
  if (!reason.empty()) GTEST_SKIP() << reason;
  // AF_CAN exists: try the interfaces a developer or CI would have (vcan0 from `ip link add vcan0 type
  // vcan`).
  for (const char* name : {"vcan0", "can0"}) {
    try {
      SocketCanConfig config;
      config.interface = name;
      config.filters = MasterReceiveFilters();
      SocketCanTransport t = SocketCanTransport::Open(config);
      EXPECT_GE(t.fd(), 0);
      EXPECT_GT(t.interface_index(), 0);
      can_frame got;
      EXPECT_NE(t.Receive(&got, nanoseconds(0)), TransportStatus::kError);
      return;
    } catch (const std::system_error& e) {
      if (e.code().value() != ENODEV) throw;
    }
  }
  GTEST_SKIP() << "AF_CAN is available but neither vcan0 nor can0 exists (ENODEV)";
}

TEST(KinovaTransport, SocketCan_LoopbackOnVcanCarriesAFrameBetweenTwoSockets) {
  const std::string reason = SocketCanUnavailableReason();
  if (!reason.empty()) GTEST_SKIP() << reason;
  SocketCanConfig config;
  config.interface = "vcan0";
  try {
    SocketCanTransport tx = SocketCanTransport::Open(config);
    SocketCanTransport rx = SocketCanTransport::Open(config);
    const can_frame f = SampleFrame();
    ASSERT_EQ(tx.Send(f), TransportStatus::kOk);
    can_frame got;
    ASSERT_EQ(rx.Receive(&got, std::chrono::milliseconds(100)), TransportStatus::kOk);
    EXPECT_EQ(got.can_id, f.can_id);
    EXPECT_EQ(std::memcmp(got.data, f.data, 8), 0);
  } catch (const std::system_error& e) {
    if (e.code().value() == ENODEV) GTEST_SKIP() << "AF_CAN is available but vcan0 does not exist";
    throw;
  }
}

TEST(KinovaTransport, SocketCan_OpenReportsTheFailingCallAndErrnoAsASetupError) {
  SocketCanConfig config;
  config.interface = "lmnosuch0";  // a valid length (< IFNAMSIZ) that never exists
  try {
    (void)SocketCanTransport::Open(config);
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("lmnosuch0"), std::string::npos) << what;
    // Without AF_CAN the socket call fails; with it, the interface lookup does.
    if (e.code().value() == EAFNOSUPPORT) {
      EXPECT_NE(what.find("socket(PF_CAN"), std::string::npos) << what;
    } else {
      EXPECT_EQ(e.code().value(), ENODEV) << what;
    }
  }
}

TEST(KinovaTransport, SocketCan_OverlongInterfaceNameIsRejectedBeforeAnySystemCall) {
  SocketCanConfig config;
  config.interface = "an-interface-name-longer-than-ifnamsiz";
  try {
    (void)SocketCanTransport::Open(config);
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), EINVAL);
  }
}

TEST(KinovaTransport, SocketCan_ReceiveFiltersPassExactlyTheFunctionsEachSideReceives) {
  // Emulate the kernel's filter rule, (id & mask) == (filter_id & mask), on every standard id.
  auto passes = [](const std::vector<can_filter>& filters, uint32_t id) {
    for (const can_filter& f : filters)
      if ((id & f.can_mask) == (f.can_id & f.can_mask)) return true;
    return false;
  };
  const auto master = MasterReceiveFilters();
  const auto device = DeviceReceiveFilters();
  for (uint32_t id = 0; id <= CAN_SFF_MASK; ++id) {
    const FunctionInfo info = Info(static_cast<Function>(id >> kFunctionShift));
    EXPECT_EQ(passes(master, id), info.known && info.direction == Direction::kToMaster) << id;
    EXPECT_EQ(passes(device, id), info.known && info.direction == Direction::kToDevice) << id;
    EXPECT_FALSE(passes(master, id | CAN_EFF_FLAG));
    EXPECT_FALSE(passes(master, id | CAN_RTR_FLAG));
  }
}

}  // namespace
}  // namespace locomanip::kinova
