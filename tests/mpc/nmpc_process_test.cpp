// The estimator and the NMPC as processes in the whole chain, under the supervisor on the lockstep clock:
// simulator (stand_up scenario) → Go2 / Kinova drivers → stand controller (the robot stands up and holds), and in
// parallel go2.state → locomanip-estimator → "estimate" → locomanip-nmpc (+ arm.state, default reference) →
// "nmpc.plan". Nothing consumes the plan yet. Once the robot stands (t > 4 s simulated): the estimate against
// sim.truth (base height < 2 cm, velocity < 0.1 m/s), and the plans: valid, converged or capped, arriving at 60 Hz
// of simulated time, their first-stage GRFs carrying the robot's weight (± 20 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "dds_domain.hpp"
#include "deployment_edit.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/mpc/robot.hpp"
#include "locomanip/mpc/solution.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

const ipc::NamedCounter* FindCounter(const ipc::ProcessHealth& h, const char* name) {
  for (uint32_t i = 0; i < h.num_counters && i < ipc::kMaxHealthCounters; ++i) {
    if (std::string(h.counters[i].name) == name) return &h.counters[i];
  }
  return nullptr;
}

TEST(NmpcProcess, EstimateTracksTruthAndValidPlansCarryTheWeightAtSixtyHertz) {
  const test::LockedDdsDomain locked;
  const int domain = locked.id();
  // Lockstep: the supervisor's wall-clock verdicts (hang, eviction, start-up, the gates' supervisor
  // staleness) only bound a hang, so that the final mode asserted below, RUNNING, does not depend on the load
  // (deployment_edit.hpp).
  StackHarness h(WithoutWallClockVerdicts(SimulatedStandDeployment(domain, 120, R"(  - name: estimator
    executable: {bin}/locomanip-estimator
    rate_hz: 500
    rank: 1
  - name: nmpc
    executable: {bin}/locomanip-nmpc
    rate_hz: 60
    rank: 2
    critical: false
)"),
                                          {"go2-driver", "kinova-driver", "stand"}));
  h.Start();
  ASSERT_TRUE(h.WaitFor([](const auto& s) { return s.running; }, 120)) << h.Log();
  ipc::LatestReader<ipc::SimTruth> truth(h.stack(), "sim.truth");
  ipc::LatestReader<ipc::BaseEstimate> estimate(h.stack(), "estimate");
  ipc::LatestReader<ipc::NmpcPlan> plans(h.stack(), "nmpc.plan");
  ipc::LatestReader<ipc::ProcessHealth> nmpc_health(h.stack(), "health.nmpc");

  const auto description = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  const mpc::NmpcRobot robot = mpc::MakeNmpcRobot(description);
  const double weight = (robot.srb_parameters.mass + robot.arm_mass) * 9.81;

  constexpr double kStart = 4.0, kEnd = 9.0;
  int est_samples = 0, plan_samples = 0, invalid_plans = 0, bad_status = 0;
  double max_dz = 0, max_dv = 0, sum_dz2 = 0, sum_dv2 = 0, min_grf = 1e9, max_grf = -1e9;
  uint64_t first_seq = 0, last_seq = 0;
  int64_t first_stamp = 0, last_stamp = 0;
  int max_iterations = 0;
  double fint_z = 0, q_s[4] = {0, 0, 0, 0}, com_z0 = 0, com_zN = 0, max_v_truth = 0, max_v_est = 0;
  uint64_t seen_seq = 0;
  ipc::SimTruth t{};
  ipc::BaseEstimate e{};
  ipc::NmpcPlan p{};
  double last_time = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(600);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!truth.Read(&t)) continue;
    if (plans.Read(&p) && p.header.seq != seen_seq) {
      seen_seq = p.header.seq;
      const double ts = p.state_stamp_ns * 1e-9;
      if (ts >= kStart && ts <= kEnd) {
        ++plan_samples;
        if (first_seq == 0) {
          first_seq = p.header.seq;
          first_stamp = p.state_stamp_ns;
        }
        last_seq = p.header.seq;
        last_stamp = p.state_stamp_ns;
        if (!p.valid) ++invalid_plans;
        const auto st = static_cast<mpc::SolveStatus>(p.status);
        if (st != mpc::SolveStatus::kConverged && st != mpc::SolveStatus::kIterationCapped &&
            st != mpc::SolveStatus::kTimeCapped)
          ++bad_status;
        double fz = 0;
        for (int l = 0; l < 4; ++l) fz += p.u[0][3 * l + 2];
        min_grf = std::min(min_grf, fz);
        max_grf = std::max(max_grf, fz);
        max_iterations = std::max<int>(max_iterations, p.iterations);
        com_z0 = p.x[0][2];
        fint_z = p.u[0][18];
        for (int j = 0; j < 4; ++j) q_s[j] = p.x[0][18 + j];
        com_zN = p.x[p.horizon][2];
      }
    }
    if (t.sim_time_s == last_time) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    last_time = t.sim_time_s;
    // Compare the estimate with the truth of the same instant (the estimate carries its sample's time).
    if (t.sim_time_s >= kStart && estimate.Read(&e) &&
        std::fabs(e.sample_stamp_ns * 1e-9 - t.sim_time_s) < 0.0015) {
      const double dz = std::fabs(e.position[2] - t.base_position[2]);
      double dv2 = 0;
      for (int a = 0; a < 3; ++a) dv2 += std::pow(e.linear_velocity[a] - t.base_linear_velocity[a], 2);
      max_dz = std::max(max_dz, dz);
      max_dv = std::max(max_dv, std::sqrt(dv2));
      sum_dz2 += dz * dz;
      sum_dv2 += dv2;
      max_v_truth = std::max(max_v_truth, std::hypot(t.base_linear_velocity[0], t.base_linear_velocity[1], t.base_linear_velocity[2]));
      max_v_est = std::max(max_v_est, std::hypot(e.linear_velocity[0], e.linear_velocity[1], e.linear_velocity[2]));
      ++est_samples;
    }
    if (t.sim_time_s >= kEnd) break;
  }
  ipc::ProcessHealth nh{};
  const bool have_health = nmpc_health.Read(&nh);
  tools::StackSnapshot s;
  h.WaitFor([](const auto& snap) { return snap.running; }, 60, &s);

  const double rate = last_seq > first_seq ? (last_seq - first_seq) / ((last_stamp - first_stamp) * 1e-9) : 0.0;
  std::printf("estimate vs sim.truth, t = %.0f..%.0f s (%d samples): height error max %.4f m, RMS %.4f m; "
              "velocity error max %.4f m/s, RMS %.4f m/s\n",
              kStart, kEnd, est_samples, max_dz, std::sqrt(sum_dz2 / std::max(est_samples, 1)), max_dv,
              std::sqrt(sum_dv2 / std::max(est_samples, 1)));
  std::printf("nmpc.plan: %d plans seen, seq %llu..%llu over %.3f s simulated = %.2f Hz, invalid %d, bad status %d, "
              "max iterations %d; sum f_z of u_0 %.1f .. %.1f N vs weight %.1f N\n",
              plan_samples, static_cast<unsigned long long>(first_seq), static_cast<unsigned long long>(last_seq),
              (last_stamp - first_stamp) * 1e-9, rate, invalid_plans, bad_status, max_iterations, min_grf, max_grf,
              weight);
  std::printf("speeds: max |v| truth %.5f m/s, estimate %.5f m/s; last plan CoM z x_0 %.4f m, x_N %.4f m, reference "
              "(nominal CoM height) %.4f m\n",
              max_v_truth, max_v_est, com_z0, com_zN, robot.nominal_com_height);
  std::printf("last plan: f_int,z of u_0 %.1f N (arm weight %.1f N), arm q_s of x_0 %.3f %.3f %.3f %.3f rad "
              "(reference %.3f %.3f %.3f %.3f)\n",
              fint_z, -robot.arm_mass * 9.81, q_s[0], q_s[1], q_s[2], q_s[3], robot.nominal_arm_q(0),
              robot.nominal_arm_q(1), robot.nominal_arm_q(2), robot.nominal_arm_q(3));
  if (have_health) {
    const auto* p50 = FindCounter(nh, "solve_p50_us");
    const auto* p99 = FindCounter(nh, "solve_p99_us");
    const auto* inv = FindCounter(nh, "invalid_solves");
    const auto* lat = FindCounter(nh, "late_solves");
    std::printf("health.nmpc: rate %.2f Hz, cycle p50 %.1f ms p99 %.1f ms max %.1f ms; solve p50 %.1f ms p99 %.1f ms; "
                "invalid %llu, late %llu (since start); status '%s'\n",
                nh.achieved_rate_hz, nh.cycle_p50_us * 1e-3, nh.cycle_p99_us * 1e-3, nh.cycle_max_us * 1e-3,
                p50 ? p50->value * 1e-3 : -1.0, p99 ? p99->value * 1e-3 : -1.0,
                static_cast<unsigned long long>(inv ? inv->value : 0),
                static_cast<unsigned long long>(lat ? lat->value : 0), nh.status_text);
  }
  ASSERT_GE(t.sim_time_s, kEnd) << "simulated time did not reach " << kEnd << " s\n" << h.Log();
  EXPECT_GT(est_samples, 100);
  EXPECT_LT(max_dz, 0.02);
  EXPECT_LT(max_dv, 0.1);
  EXPECT_GT(plan_samples, 50);
  EXPECT_NEAR(rate, 60.0, 0.5);
  EXPECT_EQ(invalid_plans, 0);
  EXPECT_EQ(bad_status, 0);
  EXPECT_NEAR(min_grf, weight, 0.2 * weight);
  EXPECT_NEAR(max_grf, weight, 0.2 * weight);
  EXPECT_TRUE(have_health);
  // No fault all along: with the wall-clock verdicts bounding only a hang, nothing but a real failure can
  // leave RUNNING (the NMPC is not critical: even its death would not).
  EXPECT_EQ(s.status.mode, ipc::SafetyMode::kRunning) << s.status.reason;
}

}  // namespace
}  // namespace locomanip::test
