// Claims about the run evaluation (tools/sim/evaluation.hpp), in process:
//   - the achieved motion is the trunk velocity in the heading frame and the world-z angular rate, whatever the yaw
//     and the tilt;
//   - the tracking error is mean |e| / RMS e over exactly the steps whose command is nonzero;
//   - the series is sampled every 20 ms of simulated time; the solve-time percentiles are nearest-rank; the valid
//     fraction and status counts match the plans fed; rows beyond the reserved capacity are dropped and counted;
//   - Record is allocation-free;
//   - through the real channels: a reference is a command while fresh, a zero command when stale or absent; each
//     new plan is seen once, a skipped seq is counted as missed;
//   - the CSV has the documented header and one line per row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "alloc_guard.hpp"
#include "ipc/segment.hpp"
#include "sim_test_support.hpp"
#include "tools/sim/evaluation.hpp"

namespace locomanip::sim {
namespace {

ipc::SimTruth Truth(double t, double yaw = 0, double roll = 0) {
  ipc::SimTruth s{};
  s.sim_time_s = t;
  // q = qz(yaw) · qx(roll)
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2), cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  s.base_quat[0] = cy * cr;
  s.base_quat[1] = cy * sr;
  s.base_quat[2] = sy * sr;
  s.base_quat[3] = sy * cr;
  s.base_position[2] = 0.3;
  return s;
}

std::map<std::string, std::string> Fields(RunEvaluation& e) {
  std::map<std::string, std::string> m;
  for (const auto& [k, v] : e.SummaryFields()) m[k] = record::DumpJson(v);  // the text the file holds
  return m;
}

TEST(SimEvaluation, AchievedMotionIsInTheHeadingFrameWithTheWorldYawRate) {
  ipc::SimTruth s = Truth(0, M_PI / 2);  // facing +y
  s.base_linear_velocity[0] = 0.0;
  s.base_linear_velocity[1] = 1.0;  // world +y = forward
  s.base_angular_velocity[2] = 0.5;
  HeadingMotion m = HeadingFrameMotion(s);
  EXPECT_NEAR(m.vx, 1.0, 1e-12);
  EXPECT_NEAR(m.vy, 0.0, 1e-12);
  EXPECT_NEAR(m.yaw_rate, 0.5, 1e-12);
  EXPECT_NEAR(m.yaw, M_PI / 2, 1e-12);

  s.base_linear_velocity[0] = 1.0;  // world +x = to the right of a robot facing +y
  s.base_linear_velocity[1] = 0.0;
  m = HeadingFrameMotion(s);
  EXPECT_NEAR(m.vx, 0.0, 1e-12);
  EXPECT_NEAR(m.vy, -1.0, 1e-12);

  // Rolled by 90°: the trunk's y axis points up, so a body-y rate is a yaw rate.
  ipc::SimTruth r = Truth(0, 0, M_PI / 2);
  r.base_angular_velocity[1] = 0.7;
  m = HeadingFrameMotion(r);
  EXPECT_NEAR(m.roll, M_PI / 2, 1e-9);
  EXPECT_NEAR(m.yaw_rate, 0.7, 1e-12);
}

TEST(SimEvaluation, TrackingErrorCountsOnlyTheStepsWithANonzeroCommand) {
  RunEvaluation e("", {});
  Command go;
  go.vx = 0.5;
  go.vy = -0.2;
  go.yaw_rate = 0.3;
  go.fresh = true;
  const Command zero;
  // 1 kHz: 100 steps at rest with no command, then 200 steps commanded (robot moving at vx 0.3), then 100 at rest.
  for (int k = 0; k <= 400; ++k) {
    ipc::SimTruth s = Truth(k * 1e-3);
    const bool commanded = k > 100 && k <= 300;  // step k accounts for (t_{k-1}, t_k]
    if (commanded) s.base_linear_velocity[0] = 0.3;
    e.Record(s, commanded ? go : zero, nullptr, 0);
  }
  EXPECT_NEAR(e.command_active_s(), 0.2, 1e-9);
  const auto mean = e.mean_abs_error(), rms = e.rms_error();
  EXPECT_NEAR(mean[0], 0.2, 1e-9);
  EXPECT_NEAR(rms[0], 0.2, 1e-9);
  EXPECT_NEAR(mean[1], 0.2, 1e-9);
  EXPECT_NEAR(mean[2], 0.3, 1e-9);
  EXPECT_NEAR(rms[2], 0.3, 1e-9);
  EXPECT_NEAR(mean[3], std::hypot(0.2, 0.2), 1e-9);
  const auto f = Fields(e);
  EXPECT_EQ(f.at("reference_fresh_s"), "0.2");
  EXPECT_EQ(f.at("command_active_s"), "0.2");
  EXPECT_EQ(f.at("nmpc_plans"), "0");
  EXPECT_EQ(f.at("nmpc_solve_ms_p50"), "null");
  // 0 .. 400 ms every 20 ms.
  ASSERT_EQ(e.rows(), 21u);
  for (std::size_t i = 0; i < e.rows(); ++i) EXPECT_NEAR(e.series()[i].t, 0.02 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(e.series()[5].cmd_vx, 0.0);   // t = 0.1 s: step 100, not yet commanded
  EXPECT_EQ(e.series()[10].cmd_vx, 0.5);  // t = 0.2 s: step 200, commanded
  EXPECT_EQ(e.series()[10].vx, 0.3);
  EXPECT_EQ(e.series()[10].cmd_fresh, 1.0);
  EXPECT_EQ(e.series()[20].cmd_fresh, 0.0);
}

TEST(SimEvaluation, NoCommandMeansUndefinedTrackingErrorNotZero) {
  RunEvaluation e("", {});
  for (int k = 0; k < 50; ++k) e.Record(Truth(k * 1e-3), Command{}, nullptr, 0);
  const auto f = Fields(e);
  EXPECT_EQ(f.at("command_active_s"), "0");
  EXPECT_EQ(f.at("track_vx_err_mean_mps"), "null");
  EXPECT_EQ(f.at("track_v_err_rms_mps"), "null");
  EXPECT_EQ(f.at("reference"), "\"absent\"");
}

TEST(SimEvaluation, SolveTimePercentilesValidFractionAndStatusCounts) {
  RunEvaluation e("", {});
  ipc::NmpcPlan plan{};
  for (int i = 0; i < 60; ++i) {
    plan.header.seq = static_cast<uint64_t>(i + 1);
    plan.solve_ms = static_cast<float>(i % 10 + 1);  // 1 .. 10 ms, six times each
    plan.valid = i % 4 != 0;                          // 45 of 60 valid
    plan.status = plan.valid ? 1 : 8;
    e.Record(Truth(i * 0.01), Command{}, &plan, i == 30 ? 2 : 0);
    e.Record(Truth(i * 0.01 + 0.005), Command{}, nullptr, 0);
  }
  EXPECT_EQ(e.plans(), 60u);
  EXPECT_EQ(e.SolvePercentileMs(0.5), 5.0);
  EXPECT_EQ(e.SolvePercentileMs(0.99), 10.0);
  EXPECT_EQ(e.SolvePercentileMs(0.0), 1.0);
  const auto f = Fields(e);
  EXPECT_EQ(f.at("nmpc_plans"), "60");
  EXPECT_EQ(f.at("nmpc_plans_missed"), "2");
  EXPECT_EQ(f.at("nmpc_valid_fraction"), "0.75");
  EXPECT_EQ(f.at("nmpc_invalid_plans"), "15");
  EXPECT_EQ(f.at("nmpc_status_counts"), "\"1:45,8:15\"");
  EXPECT_EQ(f.at("nmpc_solve_ms_p50"), "5");
  EXPECT_EQ(f.at("nmpc_solve_ms_p99"), "10");
  EXPECT_EQ(f.at("nmpc_solve_ms_max"), "10");
  EXPECT_EQ(f.at("nmpc_solve_ms_mean"), "5.5");
  // The series carries the running valid fraction: after the first plan (invalid) it is 0.
  EXPECT_EQ(e.series().front().nmpc_valid_fraction, 0.0);
  EXPECT_EQ(e.series().front().nmpc_solve_ms, 1.0);
  // No plan says how many iterations it took: the iteration counts say so, and there is no per-iteration
  // time.
  EXPECT_EQ(f.at("nmpc_iteration_counts"), "\"0:60\"");
  EXPECT_EQ(f.at("nmpc_ms_per_iteration_p50"), "null");
}

TEST(SimEvaluation, IterationCountsAndTheSolveTimePerIteration) {
  // A time-capped solver on a host that slows down: 3 iterations at 4 ms each, then 2 at 5 ms (and one plan
  // beyond the counts' last bucket). The per-iteration time shows the slower host, the counts the lost
  // iteration.
  RunEvaluation e("", {});
  ipc::NmpcPlan plan{};
  for (int i = 0; i < 41; ++i) {
    plan.header.seq = static_cast<uint64_t>(i + 1);
    plan.iterations = i < 20 ? 3 : i < 40 ? 2 : 40;
    plan.solve_ms = i < 20 ? 12.0f : i < 40 ? 10.0f : 200.0f;
    e.Record(Truth(i * 0.01), Command{}, &plan, 0);
  }
  const auto f = Fields(e);
  EXPECT_EQ(f.at("nmpc_iteration_counts"), "\"2:20,3:20,32:1\"");
  EXPECT_EQ(e.PerIterationPercentileMs(0.0), 4.0);
  EXPECT_EQ(e.PerIterationPercentileMs(1.0), 5.0);
  EXPECT_EQ(f.at("nmpc_ms_per_iteration_p50"), "5");  // nearest rank 21 of 41: the first of the 5 ms ones
}

TEST(SimEvaluation, RecordIsAllocationFreeAndDropsRowsBeyondTheReservedCapacity) {
  EvaluationConfig c;
  c.expected_duration_s = 0.1;  // 5 rows + 16 spare reserved
  c.max_plan_rate_hz = 100;     // 10 + 16 plans
  RunEvaluation e("", c);
  ipc::NmpcPlan plan{};
  plan.solve_ms = 3;
  plan.valid = 1;
  Command go;
  go.vx = 1;
  std::size_t allocations = 0;
  {
    locomanip::test::AllocationGuard guard;
    for (int k = 0; k < 2000; ++k) e.Record(Truth(k * 1e-3), go, k % 10 == 0 ? &plan : nullptr, 0);
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(e.rows(), e.series().capacity());
  EXPECT_EQ(e.rows() + e.rows_dropped(), 100u);  // 0 .. 1.98 s every 20 ms
  EXPECT_GT(e.rows_dropped(), 0u);
  EXPECT_EQ(e.plans(), 200u);  // the statistics stay exact
  const auto f = Fields(e);
  EXPECT_EQ(f.at("nmpc_solve_samples_dropped"), std::to_string(200 - 26));
  EXPECT_EQ(f.at("series_rows_dropped"), std::to_string(e.rows_dropped()));
}

TEST(SimEvaluation, ReadsTheChannelsFreshReferenceIsACommandStaleOrAbsentIsZero) {
  test::TestStack stack("ev");
  EvaluationConfig c;
  c.reference_timeout_ns = 50'000'000;
  RunEvaluation e(stack.name(), c);
  ipc::LatestWriter<ipc::Reference> ref_out(stack.name(), "reference");
  ipc::LatestWriter<ipc::NmpcPlan> plan_out(stack.name(), "nmpc.plan");
  ipc::Reference ref{};
  ref.velocity[0] = 0.4;
  ref.yaw_rate = -0.2;
  ipc::NmpcPlan plan{};
  plan.valid = 1;
  // 0 .. 99 ms: nothing written (absent). 100 ms: one reference; fresh until 150 ms, then stale.
  // Plans at 20 ms and 40 ms; at 60 ms two at once (the first is never seen).
  for (int k = 0; k <= 200; ++k) {
    const int64_t now = k * 1'000'000LL;
    if (k == 100) ref_out.Publish(ref, now);
    if (k == 20 || k == 40 || k == 60) {
      plan.solve_ms = static_cast<float>(k);
      plan_out.Publish(plan, now);
      if (k == 60) {
        plan.solve_ms = 61;
        plan_out.Publish(plan, now);
      }
    }
    e.Step(Truth(k * 1e-3), now);
  }
  // The reference is fresh at steps k = 100 .. 150; step k accounts for (t_{k-1}, t_k]: 51 ms.
  EXPECT_NEAR(e.command_active_s(), 0.051, 1e-9);
  EXPECT_NEAR(e.mean_abs_error()[0], 0.4, 1e-12);
  EXPECT_NEAR(e.mean_abs_error()[2], 0.2, 1e-12);
  EXPECT_EQ(e.plans(), 3u);
  const auto f = Fields(e);
  EXPECT_EQ(f.at("reference"), "\"received\"");
  EXPECT_EQ(f.at("reference_messages"), "1");
  EXPECT_EQ(f.at("nmpc_plans_missed"), "1");
  EXPECT_EQ(f.at("nmpc_solve_ms_max"), "61");
  // The series: cmd_fresh 0 before 100 ms and after 150 ms, the command while fresh.
  for (const SeriesRow& r : e.series()) {
    const bool fresh = r.t >= 0.1 - 1e-9 && r.t <= 0.15 + 1e-9;
    EXPECT_EQ(r.cmd_fresh, fresh ? 1.0 : 0.0) << r.t;
    EXPECT_EQ(r.cmd_vx, fresh ? 0.4 : 0.0) << r.t;
  }
}

TEST(SimEvaluation, SeriesCsvHasTheDocumentedHeaderAndOneLinePerRow) {
  RunEvaluation e("", {});
  for (int k = 0; k <= 100; ++k) e.Record(Truth(k * 1e-3), Command{}, nullptr, 0);
  const std::string path = test::TestDir() + "/eval_series." + std::to_string(::getpid()) + ".csv";
  std::string error;
  ASSERT_TRUE(e.WriteSeriesCsv(path, &error)) << error;
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  // The original 17 columns first, in their order; then the arm (Fig. 5) and the cart.
  EXPECT_EQ(line,
            "t,cmd_vx,cmd_vy,cmd_yaw_rate,cmd_fresh,vx,vy,yaw_rate,x,y,z,roll,pitch,yaw,nmpc_plans,"
            "nmpc_valid_fraction,nmpc_solve_ms,arm_q_ref_0,arm_q_ref_1,arm_q_ref_2,arm_q_ref_3,arm_q_0,arm_q_1,"
            "arm_q_2,arm_q_3,cart_x,cart_y");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 26) << line;
  }
  EXPECT_EQ(rows, 6u);  // 0 .. 100 ms every 20 ms
  EXPECT_FALSE(e.WriteSeriesCsv("/nonexistent-dir/series.csv", &error));
  EXPECT_NE(error.find("/nonexistent-dir/series.csv"), std::string::npos);
  std::remove(path.c_str());
}

TEST(SimEvaluation, SeriesHasTheReferenceArmTargetsAgainstTheSimulatedArmJoints) {
  RunEvaluation e("", {});
  Command cmd;
  cmd.fresh = true;
  cmd.arm_q = {0.1, 3.7, 5.5, -0.2};
  for (int k = 0; k <= 40; ++k) {
    ipc::SimTruth truth = Truth(k * 1e-3);
    for (int j = 0; j < ipc::kArmJoints; ++j) truth.arm_q[j] = 0.5 * j + 1e-3 * k;
    e.Record(truth, k < 20 ? cmd : Command{}, nullptr, 0);  // from 20 ms on: no fresh reference
  }
  ASSERT_EQ(e.rows(), 3u);  // 0, 20, 40 ms
  const SeriesRow& first = e.series()[0];
  EXPECT_EQ(first.arm_q_ref[1], 3.7);
  EXPECT_EQ(first.arm_q_ref[3], -0.2);
  EXPECT_EQ(first.arm_q[2], 1.0);
  const SeriesRow& later = e.series()[2];
  EXPECT_TRUE(std::isnan(later.arm_q_ref[0])) << "no fresh reference: no target, not a stale one";
  EXPECT_NEAR(later.arm_q[1], 0.5 + 0.040, 1e-12);
  EXPECT_TRUE(std::isnan(later.cart_x)) << "no cart watched";
  EXPECT_EQ(Fields(e).at("cart_present"), "false");
  EXPECT_EQ(Fields(e).at("cart_displacement_x_m"), "null");
}

TEST(SimEvaluation, CartDisplacementIsMeasuredFromItsFirstPositionForwardAndBackward) {
  RunEvaluation e("", {});
  double cart[3] = {0.75, 0.1, 0.1};  // stands in for the cart's row of mjData::xpos
  e.WatchCart(cart);
  {
    locomanip::test::AllocationGuard guard;
    for (int k = 0; k <= 3000; ++k) {
      // Forward 1.2 m over 1.5 s, then back to 0.4 m behind the start.
      const double s = k * 1e-3;
      cart[0] = 0.75 + (s < 1.5 ? 0.8 * s : 1.2 - 1.067 * (s - 1.5));
      cart[1] = 0.1 + 0.01 * s;
      e.Record(Truth(s), Command{}, nullptr, 0);
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  const auto f = Fields(e);
  EXPECT_EQ(f.at("cart_present"), "true");
  EXPECT_NEAR(std::stod(f.at("cart_initial_x_m")), 0.75, 1e-9);
  EXPECT_NEAR(std::stod(f.at("cart_max_forward_m")), 1.2, 1e-3);
  EXPECT_NEAR(std::stod(f.at("cart_displacement_x_m")), 1.2 - 1.067 * 1.5, 1e-6);
  EXPECT_NEAR(std::stod(f.at("cart_max_backward_m")), 1.067 * 1.5 - 1.2, 1e-6);
  EXPECT_NEAR(std::stod(f.at("cart_displacement_y_m")), 0.03, 1e-6);
  EXPECT_NEAR(e.series()[50].cart_x, 0.75 + 0.8, 1e-9);  // t = 1.0 s
}

}  // namespace
}  // namespace locomanip::sim

namespace locomanip::sim {
namespace {

TEST(SimEvaluation, EstimatorDriftIsMeasuredAgainstTheTruthOfTheSampleInstantPerMetreWalked) {
  test::TestStack stack("evest");
  RunEvaluation e(stack.name(), EvaluationConfig{});
  ipc::LatestWriter<ipc::BaseEstimate> est_out(stack.name(), "estimate");
  // The robot walks +x at 0.5 m/s for 2 s; the estimate starts 1 m off (an arbitrary origin, not drift), lags
  // one step (it is of the previous sample) and drifts +y by 1 cm per metre walked; its velocity is 0.1 m/s off.
  for (int k = 1; k <= 2000; ++k) {
    const int64_t now = k * 1'000'000LL;
    ipc::SimTruth t = Truth(k * 1e-3);
    t.base_position[0] = 0.5 * k * 1e-3;
    t.base_linear_velocity[0] = 0.5;
    if (k > 1) {
      ipc::BaseEstimate est{};
      const double x_sample = 0.5 * (k - 1) * 1e-3;
      est.sample_stamp_ns = (k - 1) * 1'000'000LL;
      est.position[0] = x_sample + 1.0;
      est.position[1] = 0.01 * x_sample;
      est.linear_velocity[0] = 0.6;
      est_out.Publish(est, now);
    }
    e.Step(t, now);
  }
  const auto f = Fields(e);
  EXPECT_EQ(f.at("estimator_samples"), "1999");
  EXPECT_EQ(f.at("estimator_samples_unmatched"), "0");
  const double path = std::stod(f.at("estimator_path_m"));
  EXPECT_NEAR(path, 0.5 * 1.998, 1e-6);
  EXPECT_NEAR(std::stod(f.at("estimator_drift_per_m")), 0.01, 1e-6);
  EXPECT_NEAR(std::stod(f.at("estimator_velocity_rms_mps")), 0.1, 1e-9);
}

}  // namespace
}  // namespace locomanip::sim
