// Unit tests of the replay pieces that need no running stack: the recorder process the supervisor adds for
// --record (daemon/supervisor/deployment_config.hpp), the field-by-field comparison (tools/replay/compare.hpp) and
// the plan-validity count (tools/replay/plan_validity.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <memory>

#include "config/loader/config_node.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "record/message_layout.hpp"
#include "tools/replay/compare.hpp"
#include "tools/replay/plan_validity.hpp"

namespace locomanip::replay {
namespace {

constexpr const char* kDeployment = R"(
stack: t
mode: simulation
clock: lockstep
variables:
  seed: "3"
processes:
  - {name: sim, executable: locomanip-sim, rate_hz: 1000, clock_master: true}
  - {name: controller, executable: locomanip-stand, rate_hz: 500, rank: 3}
)";

bool Has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

TEST(RecorderProcess, LockstepRecorderIsARank7ParticipantAtTheMastersRate) {
  auto d = daemon::ParseDeploymentConfig(kDeployment, "/x/sim.yaml");
  daemon::AddRecorderProcess(&d, "/tmp/run.mcap");
  ASSERT_EQ(d.processes.size(), 3u);
  const daemon::ProcessConfig& r = d.processes.back();
  EXPECT_EQ(r.name, "record");
  EXPECT_EQ(r.executable, "locomanip-record");
  EXPECT_EQ(r.rank, 7);
  EXPECT_DOUBLE_EQ(r.rate_hz, 1000);  // counted by the master's --lockstep-participants: it waits for the recorder
  EXPECT_FALSE(r.critical);
  EXPECT_EQ(r.restart, daemon::RestartPolicy::kNever);
  EXPECT_TRUE(Has(r.args, "/tmp/run.mcap"));
  EXPECT_TRUE(Has(r.args, "/x/sim.yaml"));
  EXPECT_TRUE(Has(r.args, "clock=lockstep"));
  EXPECT_TRUE(Has(r.args, "var.seed=3"));
  EXPECT_THROW(daemon::AddRecorderProcess(&d, "/tmp/again.mcap"), config::ConfigError);  // one recorder
}

TEST(RecorderProcess, WallClockRecorderHasNoRateCheck) {
  auto d = daemon::ParseDeploymentConfig(kDeployment, "/x/sim.yaml");
  d.clock = daemon::ClockKind::kWall;
  daemon::AddRecorderProcess(&d, "/tmp/run.mcap");
  EXPECT_DOUBLE_EQ(d.processes.back().rate_hz, 0);
  EXPECT_TRUE(Has(d.processes.back().args, "clock=wall"));
}

RecordedMessage Msg(int64_t stamp, const ipc::Go2Command& c) {
  ipc::Go2Command m = c;
  m.header.stamp_ns = stamp;
  m.header.seq = static_cast<uint64_t>(stamp);
  RecordedMessage r;
  r.stamp_ns = stamp;
  r.seq = m.header.seq;
  r.bytes.assign(reinterpret_cast<const char*>(&m), sizeof(m));
  return r;
}

TEST(Compare, IdenticalDifferentAndWithinTolerance) {
  const record::MessageLayout* layout = record::FindMessageLayout(ipc::Go2Command::kTypeName);
  ASSERT_NE(layout, nullptr);
  ipc::Go2Command c{};
  c.tau[3] = 1.5f;
  std::vector<RecordedMessage> rec{Msg(0, c), Msg(2, c), Msg(4, c)};
  std::vector<RecordedMessage> same = rec;
  // The writer's pid differs from run to run: ignored by rule.
  for (auto& m : same) m.bytes[offsetof(ipc::MsgHeader, writer_id)] = 7;
  CompareOptions o;
  o.ignore = {"header.writer_id"};
  ChannelComparison r = Compare("go2.command", *layout, rec, same, 0, 10, o);
  EXPECT_TRUE(r.ok) << r.verdict;
  EXPECT_EQ(r.identical, 3u);

  ipc::Go2Command d = c;
  d.tau[3] = 1.75f;
  std::vector<RecordedMessage> changed{Msg(0, c), Msg(2, d), Msg(4, c)};
  r = Compare("go2.command", *layout, rec, changed, 0, 10, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.verdict.find("field tau[3] differs"), std::string::npos) << r.verdict;
  ASSERT_FALSE(r.fields.empty());
  EXPECT_EQ(r.fields[0].field, "tau[3]");
  EXPECT_DOUBLE_EQ(r.fields[0].max_abs, 0.25);
  EXPECT_NEAR(r.fields[0].rms, 0.25 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(r.first_difference_ns, 2);

  o.tolerance = 0.3;
  r = Compare("go2.command", *layout, rec, changed, 0, 10, o);
  EXPECT_TRUE(r.ok) << r.verdict;

  // A missing message is a failure on the lockstep clock, whatever the tolerance.
  std::vector<RecordedMessage> fewer{Msg(0, c), Msg(2, c)};
  r = Compare("go2.command", *layout, rec, fewer, 0, 10, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.verdict.find("3 recorded vs 2 replayed"), std::string::npos) << r.verdict;
}

TEST(Compare, LeavesCoverNestedArrays) {
  const record::MessageLayout* layout = record::FindMessageLayout("locomanip.NmpcPlan");
  ASSERT_NE(layout, nullptr);
  const auto leaves = Leaves(*layout);
  bool found = false;
  for (const auto& l : leaves) found |= l.path == "x[16][31]";
  EXPECT_TRUE(found);
}


RecordedMessage PlanMessage(uint8_t status, bool valid, uint16_t iterations) {
  auto plan = std::make_unique<ipc::NmpcPlan>();
  plan->status = status;
  plan->valid = valid ? 1 : 0;
  plan->iterations = iterations;
  RecordedMessage m;
  m.bytes.assign(reinterpret_cast<const char*>(plan.get()), sizeof(ipc::NmpcPlan));
  return m;
}

TEST(PlanValidity, CountsValidPlansStatusesAndIterationsAndSkipsForeignSizes) {
  std::vector<RecordedMessage> plans = {PlanMessage(3, true, 3), PlanMessage(7, false, 3), PlanMessage(7, false, 2),
                                        PlanMessage(8, false, 4)};
  RecordedMessage foreign;
  foreign.bytes = "not a plan";
  plans.push_back(foreign);
  const PlanValidity v = CountPlanValidity(plans);
  EXPECT_EQ(v.plans, 4);
  EXPECT_EQ(v.valid, 1);
  EXPECT_DOUBLE_EQ(v.ValidFraction(), 0.25);
  EXPECT_DOUBLE_EQ(v.mean_iterations, 3.0);
  EXPECT_EQ(v.status_counts.at(7), 2);
  EXPECT_EQ(v.status_counts.at(3), 1);
  EXPECT_EQ(v.status_counts.at(8), 1);
  const std::string text = Describe(v);
  EXPECT_NE(text.find("valid 1 (25.0 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("constraint_violation:2"), std::string::npos) << text;
  EXPECT_NE(text.find("late:1"), std::string::npos) << text;
  // Only the messages stamped within the window count (every one here is stamped 0).
  EXPECT_EQ(CountPlanValidity(plans, 1, 10).plans, 0);
  EXPECT_EQ(CountPlanValidity(plans, 0, 0).plans, 4);
}

}  // namespace
}  // namespace locomanip::replay
