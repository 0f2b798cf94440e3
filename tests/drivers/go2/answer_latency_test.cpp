// The Go2 driver's LowState → LowCmd latency through the chain (drivers/go2/answer_latency.hpp).
#include "drivers/go2/answer_latency.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace locomanip::go2 {
namespace {

TEST(AnswerLatency, EndToEndIsTheAgeAtTakePlusTakeToWriteOncePerAnsweredState) {
  auto timing = std::make_unique<runtime::TimingRecord>();
  AnswerLatency latency(timing.get());
  latency.OnStateTaken(1'000'000, 300'000);  // taken at 1 ms, 0.3 ms after the robot published it
  latency.OnStateTaken(3'000'000, 100'000);
  ipc::Go2Command c{};
  c.estimate_sample_stamp_ns = 1'000'000;  // the estimate came from the first state
  c.state_stamp_ns = 3'000'000;            // the joint feedback from the second
  latency.OnCommandWritten(3'400'000, c);
  latency.OnCommandWritten(5'000'000, c);  // the same command again: the states were answered already
  const auto& e2e = timing->Extra(1);
  ASSERT_EQ(e2e.count(), 1u);
  EXPECT_DOUBLE_EQ(e2e.max(), 2700.0);  // 0.3 + (3.4 − 1.0) ms
  const auto& direct = timing->Extra(2);
  ASSERT_EQ(direct.count(), 1u);
  EXPECT_DOUBLE_EQ(direct.max(), 400.0);
  EXPECT_EQ(timing->Extra(0).count(), 2u);
  EXPECT_STREQ(timing->extras[1].name, "end_to_end_us");
}

TEST(AnswerLatency, AStateTakenWithoutAnAgeCountsFromItsTakeAndAForgottenOneNotAtAll) {
  auto timing = std::make_unique<runtime::TimingRecord>();
  AnswerLatency latency(timing.get());
  latency.OnStateTaken(1'000'000, -1);  // the lockstep clock: no age at take
  ipc::Go2Command c{};
  c.estimate_sample_stamp_ns = 1'000'000;
  latency.OnCommandWritten(3'000'000, c);
  ASSERT_EQ(timing->Extra(1).count(), 1u);
  EXPECT_DOUBLE_EQ(timing->Extra(1).max(), 2000.0);
  EXPECT_EQ(timing->Extra(0).count(), 0u);
  for (int k = 0; k < AnswerLatency::kRemembered; ++k) latency.OnStateTaken(10'000'000 + k, 0);
  c.estimate_sample_stamp_ns = 999;  // never taken (or long forgotten): not a measurement
  latency.OnCommandWritten(20'000'000, c);
  EXPECT_EQ(timing->Extra(1).count(), 1u);
}

TEST(AnswerLatency, WithoutATimingRecordEveryCallIsANoOp) {
  AnswerLatency latency(nullptr);
  latency.OnStateTaken(1, 1);
  ipc::Go2Command c{};
  c.estimate_sample_stamp_ns = 1;
  latency.OnCommandWritten(2, c);  // must not crash
  SUCCEED();
}

}  // namespace
}  // namespace locomanip::go2
