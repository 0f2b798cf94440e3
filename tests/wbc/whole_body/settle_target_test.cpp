// Claims about the settle target (settle_target.hpp): the trunk brakes from the last tracked velocity with a
// consistent position, velocity and acceleration; the feet that are down stay down whatever the schedule says
// later, the feet in swing land at their scheduled touchdown and stay down; the feet down carry the robot's
// weight in equal shares; the trunk levels at the last yaw and height.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "wbc/whole_body/settle_target.hpp"

namespace locomanip::wbc {
namespace {

mpc::GaitSchedule Trot() {
  mpc::GaitParameters p;
  p.type = mpc::GaitType::kTrot;
  p.step_time = 0.2;
  p.start_time = 3.0;
  return mpc::GaitSchedule(p);
}

PlanSample LastTracked() {
  PlanSample s;
  s.p = Eigen::Vector3d(2.0, -0.1, 0.30);
  s.v = Eigen::Vector3d(0.5, 0.1, 0.05);
  s.theta = Eigen::Vector3d(0.05, -0.03, 0.4);
  s.omega = Eigen::Vector3d(0.2, 0.1, 0.3);
  s.tau_arm = Eigen::Vector4d(1, 2, 3, 4);
  s.q_arm = Eigen::Vector4d(0.1, 3.8, 5.6, 0.0);
  s.qd_arm = Eigen::Vector4d(1, 1, 1, 1);
  return s;
}

TEST(SettleTarget, BrakesToRestWithConsistentDerivatives) {
  const SettleConfig config;  // τ = 0.2 s
  SettleTarget settle(Trot(), 19.4, 9.81, config);
  const double t0 = 5.05;
  settle.Start(t0, LastTracked(), Trot().ContactAt(t0));
  PlanSample a, b, c;
  settle.Sample(t0, &a);
  EXPECT_NEAR((a.p - LastTracked().p).norm(), 0.0, 1e-12);
  EXPECT_NEAR(a.v.x(), 0.5, 1e-12);
  EXPECT_NEAR(a.v.z(), 0.0, 1e-12) << "no vertical motion";
  const double h = 1e-5;
  for (const double s : {2 * h, 0.05, 0.2, 0.6}) {  // inside the settle (before t0 it holds the start)
    settle.Sample(t0 + s - h, &a);
    settle.Sample(t0 + s, &b);
    settle.Sample(t0 + s + h, &c);
    EXPECT_NEAR(((c.p - a.p) / (2 * h) - b.v).norm(), 0.0, 1e-8) << s;
    EXPECT_NEAR(((c.v - a.v) / (2 * h) - b.a).norm(), 0.0, 1e-6) << s;
  }
  settle.Sample(t0 + 1.0, &b);
  EXPECT_LT(b.v.norm(), 0.51 * std::exp(-5.0));
  // Stops within v₀ τ: 0.1 m for 0.5 m/s.
  EXPECT_NEAR(b.p.x() - 2.0, 0.5 * 0.2 * (1 - std::exp(-5.0)), 1e-12);
  EXPECT_NEAR(b.p.z(), 0.30, 1e-12);
  EXPECT_NEAR(b.theta.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.theta.y(), 0.0, 1e-12);
  EXPECT_NEAR(b.theta.z(), 0.4, 1e-12);
  EXPECT_NEAR(b.omega.norm() + b.omega_dot.norm(), 0.0, 1e-12);
  EXPECT_EQ(b.tau_arm, LastTracked().tau_arm);
  EXPECT_EQ(b.q_arm, LastTracked().q_arm);
  EXPECT_NEAR(b.qd_arm.norm(), 0.0, 1e-12) << "the arm is held, not moved";
}

TEST(SettleTarget, FeetDownStayDownAndSwingingFeetLandAtTheirTouchdownAndStay) {
  const mpc::GaitSchedule gait = Trot();
  SettleTarget settle(gait, 19.4, 9.81, SettleConfig{});
  const double t0 = 5.05;  // pair A (FR, RL) down, pair B (FL, RR) in swing until 5.2
  const mpc::ContactMask at_t0 = gait.ContactAt(t0);
  ASSERT_TRUE(at_t0[0] && at_t0[3] && !at_t0[1] && !at_t0[2]);
  const double touchdown = gait.NextSwitch(1, t0);
  ASSERT_NEAR(touchdown, 5.2, 1e-6);
  settle.Start(t0, LastTracked(), at_t0);
  PlanSample s;
  settle.Sample(t0 + 0.1, &s);
  EXPECT_EQ(s.contact, 0b1001);
  EXPECT_FALSE(settle.AllStance(t0 + 0.1));
  const double weight = 19.4 * 9.81;
  EXPECT_NEAR(s.force[0].z() + s.force[3].z(), weight, 1e-9);
  EXPECT_NEAR(s.force[0].z(), s.force[3].z(), 1e-12);
  EXPECT_NEAR(s.force[1].norm() + s.force[2].norm(), 0.0, 1e-12);
  // The schedule lifts pair A at 5.2; the settle keeps it down, and pair B lands.
  ASSERT_FALSE(gait.ContactAt(5.3)[0]);
  for (const double t : {touchdown + 1e-6, 5.3, 6.0, 30.0}) {
    EXPECT_TRUE(settle.AllStance(t)) << t;
    settle.Sample(t, &s);
    EXPECT_EQ(s.contact, 0b1111) << t;
    for (int l = 0; l < 4; ++l) EXPECT_NEAR(s.force[static_cast<std::size_t>(l)].z(), weight / 4, 1e-9) << t;
  }
}

TEST(SettleTarget, RejectsABadTimeConstantOrMass) {
  SettleConfig bad;
  bad.time_constant_s = 0.0;
  EXPECT_THROW(SettleTarget(Trot(), 19.4, 9.81, bad), std::invalid_argument);
  EXPECT_THROW(SettleTarget(Trot(), 0.0, 9.81, SettleConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace locomanip::wbc
