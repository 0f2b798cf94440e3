// Claims about the settle target (settle_target.hpp): the trunk brakes from the last tracked velocity with a
// consistent position, velocity and acceleration; the feet that are down stay down whatever the schedule says
// later, the feet in swing land at their scheduled touchdown and stay down; on the reference path the feet
// down carry the robot's weight with no net moment about its CoM; off it, the wrench pushes back (a sinking,
// pitching trunk gets more lift and a restoring moment); the trunk levels at the last yaw and height.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "trot_schedule.hpp"
#include "wbc/whole_body/settle_target.hpp"

namespace locomanip::wbc {
namespace {

mpc::GaitSchedule Trot() {
  return test::Trot(3.0);
}

constexpr double kMass = 19.4, kG = 9.81;

// A robot standing on four feet around its CoM, exactly on the settle's path at time s after its start.
SettleMeasurement OnPath(const Eigen::Vector3d& com0, double s, const Eigen::Vector3d& v0, double tau = 0.2) {
  SettleMeasurement m;
  const double decay = std::exp(-s / tau);
  m.com = com0 + Eigen::Vector3d(v0.x(), v0.y(), 0) * tau * (1 - decay);
  m.com_velocity = Eigen::Vector3d(v0.x(), v0.y(), 0) * decay;
  m.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double x[4] = {0.19, 0.19, -0.19, -0.19}, y[4] = {-0.13, 0.13, -0.13, 0.13};
  for (std::size_t l = 0; l < 4; ++l) m.feet[l] = Eigen::Vector3d(m.com.x() + x[l], m.com.y() + y[l], 0.0);
  return m;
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
  SettleTarget settle(Trot(), kMass, kG, config);
  const double t0 = 5.05;
  const Eigen::Vector3d com0(2.0, -0.1, 0.28);
  settle.Start(t0, LastTracked(), Trot().ContactAt(t0), OnPath(com0, 0, LastTracked().v));
  const SettleMeasurement m = OnPath(com0, 0, LastTracked().v);
  PlanSample a, b, c;
  settle.Sample(t0, m, &a);
  EXPECT_NEAR((a.p - LastTracked().p).norm(), 0.0, 1e-12);
  EXPECT_NEAR(a.v.x(), 0.5, 1e-12);
  EXPECT_NEAR(a.v.z(), 0.0, 1e-12) << "no vertical motion";
  const double h = 1e-5;
  for (const double s : {2 * h, 0.05, 0.2, 0.6}) {  // inside the settle (before t0 it holds the start)
    settle.Sample(t0 + s - h, m, &a);
    settle.Sample(t0 + s, m, &b);
    settle.Sample(t0 + s + h, m, &c);
    EXPECT_NEAR(((c.p - a.p) / (2 * h) - b.v).norm(), 0.0, 1e-8) << s;
    EXPECT_NEAR(((c.v - a.v) / (2 * h) - b.a).norm(), 0.0, 1e-6) << s;
  }
  settle.Sample(t0 + 1.0, m, &b);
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
  SettleTarget settle(gait, kMass, kG, SettleConfig{});
  const double t0 = 5.05;  // pair A (FR, RL) down, pair B (FL, RR) in swing until 5.2
  const mpc::ContactMask at_t0 = gait.ContactAt(t0);
  ASSERT_TRUE(at_t0[0] && at_t0[3] && !at_t0[1] && !at_t0[2]);
  const double touchdown = gait.NextSwitch(1, t0);
  ASSERT_NEAR(touchdown, 5.2, 1e-6);
  const Eigen::Vector3d com0(2.0, -0.1, 0.28), v0 = LastTracked().v;
  settle.Start(t0, LastTracked(), at_t0, OnPath(com0, 0, v0));
  PlanSample s;
  settle.Sample(t0 + 0.1, OnPath(com0, 0.1, v0), &s);
  EXPECT_EQ(s.contact, 0b1001);
  EXPECT_FALSE(settle.AllStance(t0 + 0.1));
  // At rest: every foot down and 3 τ = 0.6 s since the start, whichever comes later.
  EXPECT_FALSE(settle.AtRest(touchdown + 0.01)) << "feet down, trunk still braking";
  EXPECT_FALSE(settle.AtRest(t0 + 0.599));
  EXPECT_TRUE(settle.AtRest(t0 + 0.601));
  const double weight = kMass * kG;
  // On the path the pair carries the weight and the braking (a = −v₀/τ e^{−s/τ}); nothing in swing.
  const Eigen::Vector3d sum = s.force[0] + s.force[3];
  EXPECT_NEAR(sum.z(), weight, 1e-2 * weight);
  EXPECT_NEAR(sum.x(), kMass * s.a.x(), 0.05 * weight);
  EXPECT_NEAR(s.force[1].norm() + s.force[2].norm(), 0.0, 1e-12);
  // The schedule lifts pair A at 5.2; the settle keeps it down, and pair B lands.
  ASSERT_FALSE(gait.ContactAt(5.3)[0]);
  for (const double t : {touchdown + 1e-6, 5.3, 6.0, 30.0}) {
    EXPECT_TRUE(settle.AllStance(t)) << t;
    const SettleMeasurement m = OnPath(com0, t - t0, v0);
    settle.Sample(t, m, &s);
    EXPECT_EQ(s.contact, 0b1111) << t;
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
    for (std::size_t l = 0; l < 4; ++l) {
      f += s.force[l];
      moment += (m.feet[l] - m.com).cross(s.force[l]);
    }
    EXPECT_NEAR(f.z(), weight, 1e-3 * weight) << t;
    EXPECT_LT(moment.norm(), 0.5) << "no net moment about the CoM on the path, t = " << t;
    // Equal shares once the braking is over (before, it moves load to the front feet).
    if (t >= 6.0)
      for (std::size_t l = 0; l < 4; ++l) EXPECT_NEAR(s.force[l].z(), weight / 4, 0.01 * weight) << t;
  }
}

// Off the path the wrench pushes back: a trunk 2 cm low and sinking at 0.3 m/s gets m (k_p 0.02 + k_d 0.3)
// more lift; a trunk pitched nose-down by 0.1 rad gets a nose-up moment k_R 0.1 about the CoM.
TEST(SettleTarget, TheWrenchClosesTheLoopOnASinkingPitchingTrunk) {
  const SettleConfig config;
  const Eigen::Vector3d com0(2.0, -0.1, 0.28), v0 = Eigen::Vector3d::Zero();
  SettleMeasurement m = OnPath(com0, 1.0, v0);
  m.com.z() -= 0.02;
  m.com_velocity.z() = -0.3;
  const double yaw = 0.4;
  const Eigen::Matrix3d pitched = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                  Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.rotation = pitched;
  PlanSample s = LastTracked();
  s.theta.z() = yaw;
  s.v.setZero();  // settled: the path stays at com0
  SettleTarget level(Trot(), kMass, kG, config);
  level.Start(0.0, s, {true, true, true, true}, OnPath(com0, 0, v0));
  PlanSample out;
  level.Sample(1.0, m, &out);
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (std::size_t l = 0; l < 4; ++l) {
    f += out.force[l];
    moment += (m.feet[l] - m.com).cross(out.force[l]);
  }
  EXPECT_NEAR(f.z(), kMass * (kG + config.com_kp * 0.02 + config.com_kd * 0.3), 0.02 * kMass * kG);
  // Pitch about the trunk's y axis (+ is nose down): the restoring moment is about −y (world, after the yaw).
  const Eigen::Vector3d y_axis = pitched.col(1);
  EXPECT_NEAR(moment.dot(y_axis), -config.rot_kp * 0.1, 0.1 * config.rot_kp * 0.1);
}

TEST(SettleTarget, RejectsABadTimeConstantOrMass) {
  SettleConfig bad;
  bad.time_constant_s = 0.0;
  EXPECT_THROW(SettleTarget(Trot(), kMass, kG, bad), std::invalid_argument);
  EXPECT_THROW(SettleTarget(Trot(), 0.0, kG, SettleConfig{}), std::invalid_argument);
  SettleConfig negative;
  negative.rot_kd = -1;
  EXPECT_THROW(SettleTarget(Trot(), kMass, kG, negative), std::invalid_argument);
}

}  // namespace
}  // namespace locomanip::wbc
