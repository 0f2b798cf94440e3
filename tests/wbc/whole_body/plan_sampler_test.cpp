// Claims about SamplePlan (wbc/whole_body/plan_sampler.hpp): linear interpolation of the predicted SRB state
// between stages with its derivative as the acceleration, zero-order hold of the inputs (λ_int included) over
// each stage, the last stage held beyond the horizon, and a plan stamped in the future refused.
#include <gtest/gtest.h>

#include <memory>

#include "wbc/whole_body/plan_sampler.hpp"

namespace locomanip::wbc {
namespace {

std::unique_ptr<ipc::NmpcPlan> RampPlan() {
  auto plan = std::make_unique<ipc::NmpcPlan>();
  plan->state_stamp_ns = 1'000'000'000;
  plan->sampling_time = 0.02;
  plan->horizon = 8;
  for (int k = 0; k <= 8; ++k) {
    plan->x[k][0] = 0.5 * k * 0.02;      // p_x = 0.5 t
    plan->x[k][3] = 0.5 + 0.1 * k;       // ṗ_x steps of 0.1 per stage → p̈_x = 5
    plan->x[k][8] = 0.01 * k;            // yaw
    plan->x[k][18] = 0.2 * k;            // q_s[0]
  }
  for (int k = 0; k < 8; ++k) {
    plan->u[k][2] = 100.0 + k;  // f_FR,z
    plan->u[k][12] = 1.0 + k;   // u_arm[0]
    plan->u[k][18] = -43.0 - k;  // f_int,z (ui::kFint + 2)
    plan->u[k][21] = 0.5 * k;    // τ_int,z (ui::kTauInt + 2)
    plan->contact[k] = static_cast<uint8_t>(k % 2 ? 0x06 : 0x09);
  }
  return plan;
}

TEST(PlanSampler, InterpolatesTheStateAndHoldsTheInputsOverAStage) {
  const auto plan = RampPlan();
  PlanSample s;
  // 2.5 stages after the stamp.
  ASSERT_TRUE(SamplePlan(*plan, plan->state_stamp_ns + 50'000'000, &s));
  EXPECT_NEAR(s.p.x(), 0.5 * 0.05, 1e-12);
  EXPECT_NEAR(s.v.x(), 0.5 + 0.25, 1e-12);
  EXPECT_NEAR(s.a.x(), 5.0, 1e-9);
  EXPECT_NEAR(s.theta.z(), 0.025, 1e-12);
  EXPECT_NEAR(s.q_arm(0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(s.force[0].z(), 102.0);  // stage 2 held
  EXPECT_DOUBLE_EQ(s.tau_arm(0), 3.0);
  EXPECT_DOUBLE_EQ(s.lambda_int(2), -45.0);  // λ_int held like the other inputs
  EXPECT_DOUBLE_EQ(s.lambda_int(5), 1.0);
  EXPECT_DOUBLE_EQ(s.lambda_int(0), 0.0);
  EXPECT_EQ(s.contact, 0x09);
  EXPECT_FALSE(s.beyond_horizon);
}

TEST(PlanSampler, HoldsTheLastStageBeyondTheHorizonAndRefusesAPlanFromTheFuture) {
  const auto plan = RampPlan();
  PlanSample s;
  ASSERT_TRUE(SamplePlan(*plan, plan->state_stamp_ns + 1'000'000'000, &s));
  EXPECT_TRUE(s.beyond_horizon);
  EXPECT_NEAR(s.p.x(), 0.5 * 8 * 0.02, 1e-12);  // x_N
  EXPECT_DOUBLE_EQ(s.tau_arm(0), 8.0);          // u_{N−1}
  EXPECT_FALSE(SamplePlan(*plan, plan->state_stamp_ns - 100'000'000, &s));
  ipc::NmpcPlan empty{};
  EXPECT_FALSE(SamplePlan(empty, 0, &s));
}

}  // namespace
}  // namespace locomanip::wbc
