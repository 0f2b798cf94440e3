// The run evaluation end to end against the real locomanip-sim on the lockstep clock: this test is a lockstep
// participant (10 ms cycles) that writes "reference" and "nmpc.plan" like teleop and the NMPC would, to a hung
// robot (fixed base: it cannot follow the command, so the tracking error is the command itself). Claims:
//   - every plan is seen exactly once: count, valid fraction, status counts, nearest-rank solve-time percentiles;
//   - the command counts while the reference is fresh and nonzero, a stale reference is a zero command;
//   - OUT/series.csv has the documented columns, one row every 20 ms of simulated time, and agrees with the
//     summary; the existing summary keys are still there.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daemon/runtime/lockstep_clock.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/plan.hpp"
#include "sim_test_support.hpp"

namespace locomanip::sim {
namespace {

using test::Num;
using test::ReadSummary;
using test::SimProcess;
using test::TestStack;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  return out;
}

Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return csv;
  csv.header = Split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const auto& cell : Split(line)) row.push_back(std::stod(cell));  // "nan" parses to NaN
    EXPECT_EQ(row.size(), csv.header.size()) << line;
    csv.rows.push_back(row);
  }
  return csv;
}

TEST(SimEvaluationRun, LockstepRunRecordsCommandsPlansAndTheSeries) {
  TestStack stack("ev");
  const std::string scenario =
      test::WriteTempFile("hung_ev.yaml", "name: hung_eval\nbase: fixed\ninitial: {base_position_m: [0, 0, 0.6]}\n");
  const std::string out = test::TestDir() + "/sim_eval_run." + std::to_string(::getpid());
  std::filesystem::remove_all(out);
  SimProcess sim({"--stack", stack.name(), "--clock", "lockstep", "--lockstep-participants", "1", "--dds-domain",
                  "95", "--scenario", scenario, "--duration", "0.6", "--go2-driver-name", "no-driver",
                  "--reference-timeout", "0.05", "--out-dir", out, "--quiet"},
                 "sim_eval");
  {
    ipc::LatestWriter<ipc::Reference> ref_out(stack.name(), "reference");
    ipc::LatestWriter<ipc::NmpcPlan> plan_out(stack.name(), "nmpc.plan");
    runtime::LockstepClock clock(stack.name(), "teleop-and-nmpc", 10'000'000, 0);
    ipc::Reference go{};
    go.velocity[0] = 0.5;
    go.velocity[1] = -0.2;
    go.yaw_rate = 0.3;
    const double arm_target[4] = {0.1, 3.8, 5.6, -0.1};
    for (int j = 0; j < 4; ++j) go.arm_q[j] = arm_target[j];
    const ipc::Reference zero{};
    ipc::NmpcPlan plan{};
    for (int i = 0;; ++i) {
      const int64_t t = i * 10'000'000LL;
      if (clock.WaitUntil(t) != runtime::WaitStatus::kOk) break;
      // Reference: none before 100 ms; the command over [100, 300) ms; a (fresh) zero command over [300, 400);
      // the command once at 400 ms, then nothing (stale 50 ms later).
      if (i >= 10 && i < 30) ref_out.Publish(go, t);
      if (i >= 30 && i < 40) {
        ipc::Reference z = zero;
        ref_out.Publish(z, t);
      }
      if (i == 40) ref_out.Publish(go, t);
      plan.solve_ms = static_cast<float>(i % 10 + 1);  // 1 .. 10 ms, six times each over 60 cycles
      plan.valid = i % 4 != 0;
      plan.status = plan.valid ? 1 : 8;
      plan_out.Publish(plan, t);
    }
  }
  ASSERT_EQ(sim.Wait(), 0) << sim.output();

  const auto s = ReadSummary(out + "/sim_summary.json");
  // Existing keys are kept.
  for (const char* key : {"sim_time_s", "distance_m", "fell", "base_height_min_m", "scenario", "steps",
                          "final_state_hash"})
    EXPECT_TRUE(s.count(key)) << key;
  EXPECT_EQ(s.at("scenario"), "hung_eval");
  EXPECT_EQ(Num(s, "steps"), 600);

  // The planner: 60 cycles (0 .. 590 ms), each plan seen once.
  EXPECT_EQ(Num(s, "nmpc_plans"), 60);
  EXPECT_EQ(Num(s, "nmpc_plans_missed"), 0);
  EXPECT_EQ(Num(s, "nmpc_valid_fraction"), 0.75);
  EXPECT_EQ(Num(s, "nmpc_invalid_plans"), 15);
  EXPECT_EQ(s.at("nmpc_status_counts"), "1:45,8:15");
  EXPECT_EQ(Num(s, "nmpc_solve_ms_p50"), 5);
  EXPECT_EQ(Num(s, "nmpc_solve_ms_p99"), 10);
  EXPECT_EQ(Num(s, "nmpc_solve_ms_max"), 10);
  EXPECT_EQ(Num(s, "nmpc_solve_ms_mean"), 5.5);

  // The command: nonzero and fresh at the steps t = 100 .. 299 ms and 400 .. 450 ms (then stale): 251 steps.
  EXPECT_EQ(s.at("reference"), "received");
  EXPECT_EQ(Num(s, "reference_messages"), 31);
  EXPECT_NEAR(Num(s, "command_active_s"), 0.251, 1e-6);
  EXPECT_NEAR(Num(s, "reference_fresh_s"), 0.351, 1e-6);  // + the zero command over [300, 400) ms
  // The hung robot does not move: the error is (nearly) the command itself.
  EXPECT_NEAR(Num(s, "track_vx_err_mean_mps"), 0.5, 0.05);
  EXPECT_NEAR(Num(s, "track_vy_err_mean_mps"), 0.2, 0.05);
  EXPECT_NEAR(Num(s, "track_yaw_rate_err_mean_radps"), 0.3, 0.05);
  EXPECT_NEAR(Num(s, "track_v_err_mean_mps"), std::hypot(0.5, 0.2), 0.05);
  EXPECT_GE(Num(s, "track_vx_err_rms_mps"), Num(s, "track_vx_err_mean_mps") - 1e-9);  // RMS ≥ mean |e|

  // The series: 0 .. 600 ms every 20 ms.
  const std::string csv_path = out + "/series.csv";
  EXPECT_EQ(s.at("series_csv"), csv_path);
  const Csv csv = ReadCsv(csv_path);
  ASSERT_EQ(csv.header.size(), 27u);  // 17 + arm_q_ref_0..3, arm_q_0..3, cart_x, cart_y
  EXPECT_EQ(csv.header.front(), "t");
  ASSERT_EQ(csv.rows.size(), 31u);
  EXPECT_EQ(Num(s, "series_rows"), 31);
  EXPECT_EQ(Num(s, "series_rows_dropped"), 0);
  const int t = csv.column("t"), cvx = csv.column("cmd_vx"), cvy = csv.column("cmd_vy"),
            cw = csv.column("cmd_yaw_rate"), fresh = csv.column("cmd_fresh"), vx = csv.column("vx"),
            z = csv.column("z"), plans = csv.column("nmpc_plans"), valid = csv.column("nmpc_valid_fraction");
  double err_sum = 0;
  int active = 0, fresh_zero = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const auto& r = csv.rows[i];
    EXPECT_NEAR(r[static_cast<std::size_t>(t)], 0.02 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(r[static_cast<std::size_t>(z)], 0.6, 0.05) << "hung at 0.6 m";
    const bool nonzero = r[static_cast<std::size_t>(cvx)] != 0 || r[static_cast<std::size_t>(cvy)] != 0 ||
                         r[static_cast<std::size_t>(cw)] != 0;
    // Fig. 5's columns: the arm targets of the fresh reference, the simulator's arm joints; no cart here.
    const std::size_t arm_ref1 = static_cast<std::size_t>(csv.column("arm_q_ref_1"));
    const std::size_t arm1 = static_cast<std::size_t>(csv.column("arm_q_1"));
    EXPECT_TRUE(std::isfinite(r[arm1])) << r[arm1];
    EXPECT_TRUE(std::isnan(r[static_cast<std::size_t>(csv.column("cart_x"))]));
    if (nonzero) {
      EXPECT_EQ(r[arm_ref1], 3.8);
    }
    if (r[static_cast<std::size_t>(fresh)] == 0.0) {
      EXPECT_TRUE(std::isnan(r[arm_ref1])) << "no target without a reference";
    }
    if (nonzero) {
      EXPECT_EQ(r[static_cast<std::size_t>(fresh)], 1.0) << "a command is only taken from a fresh reference";
      EXPECT_EQ(r[static_cast<std::size_t>(cvx)], 0.5);
      err_sum += std::fabs(r[static_cast<std::size_t>(cvx)] - r[static_cast<std::size_t>(vx)]);
      ++active;
    } else if (r[static_cast<std::size_t>(fresh)] == 1.0) {
      ++fresh_zero;
    }
  }
  // Row at t is recorded at the step from t − 1 ms: 120 .. 300 ms (10 rows) and 420, 440 ms (2 rows).
  EXPECT_EQ(active, 12);
  EXPECT_EQ(fresh_zero, 5);  // 320 .. 400 ms: the zero command
  EXPECT_NEAR(err_sum / active, Num(s, "track_vx_err_mean_mps"), 0.05);
  EXPECT_EQ(csv.rows.back()[static_cast<std::size_t>(plans)], 60);
  EXPECT_EQ(csv.rows.back()[static_cast<std::size_t>(valid)], 0.75);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace locomanip::sim
