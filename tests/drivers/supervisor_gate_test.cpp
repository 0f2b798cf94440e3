// drivers::SupervisorGate, the output gate of both drivers and the arming gate of the controllers, judges the
// supervisor by the age of its status on the caller's clock. A status stamped in the future (a clock step, or
// a writer on another clock, as the replayer's status once was: ten years ahead) must close the gate, not
// keep it open for ever.
#include "drivers/common/output_gate.hpp"

#include <gtest/gtest.h>

#include "../ipc/test_stack.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/system.hpp"

namespace locomanip::drivers {
namespace {

constexpr int64_t kTimeoutNs = 200'000'000;

TEST(SupervisorGate, OpensOnAFreshArmedStatusAndClosesOnAStatusFromTheFuture) {
  test::TestStack stack;
  ipc::LatestWriter<ipc::SupervisorStatus> status(stack.name(), "supervisor.status");
  SupervisorGate gate(stack.name(), kTimeoutNs);
  const int64_t now = 1'000'000'000'000;
  ipc::SupervisorStatus s{};
  s.mode = ipc::SafetyMode::kRunning;
  int64_t age = 0;
  ipc::Freshness f{};

  status.Publish(s, now - 1'000'000);
  EXPECT_EQ(gate.Check(now, &age, &f), GateReason::kPass);
  EXPECT_EQ(age, 1'000'000);

  status.Publish(s, now - kTimeoutNs - 1);
  EXPECT_EQ(gate.Check(now, &age, &f), GateReason::kSupervisorStale);
  EXPECT_EQ(f, ipc::Freshness::kStale);

  // Ahead by a few ms (the reader took its time just before the supervisor published): still fresh.
  status.Publish(s, now + 5'000'000);
  EXPECT_EQ(gate.Check(now, &age, &f), GateReason::kPass);

  // Ten years ahead: closed, and named as such.
  status.Publish(s, now + 10LL * 365 * 86400 * 1'000'000'000LL);
  EXPECT_EQ(gate.Check(now, &age, &f), GateReason::kSupervisorStale);
  EXPECT_EQ(f, ipc::Freshness::kAhead);
  EXPECT_LT(age, 0);
}

}  // namespace
}  // namespace locomanip::drivers
