// The kino-centroidal model (mpc/kinocentroidal/model.hpp) against independent routes: the full 16-joint
// robot model of model/ (legs at the nominal stance) for the CoM, the centroidal momentum and the momentum
// balance, and central finite differences for the exact Jacobian and Lagrangian Hessian. Also the
// configuration file.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "config/loader/config_node.hpp"
#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/floating_arm.hpp"
#include "locomanip/model/ordering.hpp"
#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/kinocentroidal/config.hpp"
#include "locomanip/mpc/kinocentroidal/model.hpp"

namespace locomanip::mpc::kinocentroidal {
namespace {

const model::RobotDescription& Description() {
  static const model::RobotDescription d = model::LoadRobotDescription(model::DefaultRobotDescriptionPath());
  return d;
}
const KinoModel& Model() {
  static const KinoModel m(Description());
  return m;
}

struct Point {
  State x;
  Input u;
  State x_next;
  FootPositions feet;
  StageRows lambda;
};

Point RandomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Point p;
  for (int i = 0; i < kNx; ++i) p.x(i) = U(rng);
  p.x.segment<3>(xi::kP) << 0.3 * U(rng), 0.3 * U(rng), 0.3 + 0.05 * U(rng);
  p.x.segment<2>(xi::kTheta) *= 0.4;
  p.x(xi::kTheta + 2) *= 3.0;
  p.x.segment<4>(xi::kQ) += Vec4(0.0, 3.8, 5.6, 0.0);
  for (int i = 0; i < kNu; ++i) p.u(i) = 40.0 * U(rng);
  for (int l = 0; l < kNumFeet; ++l) p.u(3 * l + 2) = 60.0 + 30.0 * U(rng);
  p.u.segment<4>(ui::kQd) *= 0.01;
  for (int i = 0; i < kNx; ++i) p.x_next(i) = p.x(i) + 0.01 * U(rng);
  for (int l = 0; l < kNumFeet; ++l)
    p.feet[l] =
        Vec3(0.2 * (l < 2 ? 1 : -1), 0.15 * (l % 2 ? 1 : -1), 0.0) + 0.05 * Vec3(U(rng), U(rng), U(rng));
  for (int i = 0; i < kNumStageRows; ++i) p.lambda(i) = U(rng);
  return p;
}

// The full robot (model/'s 16-joint model) at trunk pose (p, θ), legs at the nominal stance, arm at q.
struct FullRobot {
  model::Model<double, 16> m = model::BuildRobotModel(Description());
  model::Data<double, 16> data{m};
  model::ConfigOf<double, 16> Config(const Vec3& p, const Vec3& th, const Vec4& q) const {
    model::ConfigOf<double, 16> c = model::Neutral<double, 16>();
    c.head<3>() = p;
    const Eigen::Quaterniond quat(model::RotationZYX<double>(th));
    c.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
    for (int i = 0; i < model::kNumLegJoints; ++i) c(model::kLegQpos[i]) = Description().nominal.leg_q[i];
    for (int j = 0; j < 4; ++j) c(7 + 12 + j) = q(j);
    return c;
  }
};

TEST(KinoCentroidalModel, TreeEqualsTheFullRobotWithTheLegsAtTheNominalStance) {
  FullRobot full;
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Point pt = RandomPoint(rng);
    const Vec4 q = pt.x.segment<4>(xi::kQ);
    model::CentroidalMomentumMatrix(full.m, full.data, full.Config(Vec3::Zero(), Vec3::Zero(), q));
    const KinoKinematics<double> K = Model().Kinematics(q);
    const double M = Model().mass();
    EXPECT_NEAR(M, full.data.total_mass, 1e-12);
    EXPECT_LT((K.c - full.data.p_WCcm).norm(), 1e-12);
    EXPECT_LT(((M * K.I_bar - full.data.A_G.block<3, 3>(0, 3)).norm()), 1e-11);
    EXPECT_LT(((M * K.A_k - full.data.A_G.block<3, 4>(0, 18)).norm()), 1e-11);
    EXPECT_LT(((M * K.A_l - full.data.A_G.block<3, 4>(3, 18)).norm()), 1e-11);
    // The structure of A_b the base twist relies on: k does not depend on v_o, l = M (v_o + ω × c) + A_l q̇.
    EXPECT_LT((full.data.A_G.block<3, 3>(0, 0).norm()), 1e-11);
    EXPECT_LT(((full.data.A_G.block<3, 3>(3, 0) - M * Mat3::Identity()).norm()), 1e-11);
  }
}

TEST(KinoCentroidalModel, BaseTwistReproducesTheFullRobotsCentroidalMomentum) {
  FullRobot full;
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Point pt = RandomPoint(rng);
    const Vec3 th = pt.x.segment<3>(xi::kTheta);
    const Vec4 qd = pt.u.segment<4>(ui::kQd);
    Vec3 w_T, p_dot;
    Model().BaseTwist(pt.x, qd, &w_T, &p_dot);
    model::TangentOf<double, 16> v = model::TangentOf<double, 16>::Zero();
    v.head<3>() = p_dot;
    v.segment<3>(3) = w_T;
    v.tail<4>() = qd;
    model::CentroidalMomentum(full.m, full.data,
                              full.Config(pt.x.segment<3>(xi::kP), th, pt.x.segment<4>(xi::kQ)), v);
    const double M = Model().mass();
    EXPECT_LT((full.data.h_G.tail<3>() / M - pt.x.segment<3>(xi::kVG)).norm(), 1e-10);
    EXPECT_LT((full.data.h_G.head<3>() / M - pt.x.segment<3>(xi::kK)).norm(), 1e-10);
    // And back: the momentum of a measured twist.
    Vec3 v_G, k_bar;
    Model().MomentumFromVelocity(th, pt.x.segment<4>(xi::kQ), p_dot, model::RotationZYX<double>(th) * w_T, qd,
                                 &v_G, &k_bar);
    EXPECT_LT((v_G - pt.x.segment<3>(xi::kVG)).norm(), 1e-10);
    EXPECT_LT((k_bar - pt.x.segment<3>(xi::kK)).norm(), 1e-10);
  }
}

TEST(KinoCentroidalModel, MomentumRatesAreTheNetForceAndTheMomentAboutTheCoM) {
  FullRobot full;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Point pt = RandomPoint(rng);
    const State xd = Model().Flow(pt.x, pt.u, pt.feet);
    model::CenterOfMass(
        full.m, full.data,
        full.Config(pt.x.segment<3>(xi::kP), pt.x.segment<3>(xi::kTheta), pt.x.segment<4>(xi::kQ)));
    const Vec3 c_W = full.data.p_WCcm;
    Vec3 F = Vec3::Zero(), tau = Vec3::Zero();
    for (int l = 0; l < kNumFeet; ++l) {
      const Vec3 f = pt.u.segment<3>(3 * l);
      F += f;
      tau += (pt.feet[l] - c_W).cross(f);
    }
    const double M = Model().mass();
    EXPECT_LT((M * xd.segment<3>(xi::kVG) - (F + M * Model().gravity())).norm(), 1e-10);
    EXPECT_LT((M * xd.segment<3>(xi::kK) - tau).norm(), 1e-9);
    EXPECT_EQ(xd.segment<4>(xi::kQ), pt.u.segment<4>(ui::kQd));
    // θ̇ maps to the base angular velocity through E_B.
    Vec3 w_T, p_dot;
    Model().BaseTwist(pt.x, pt.u.segment<4>(ui::kQd), &w_T, &p_dot);
    const Vec3 w_from_rates = model::EulerRatesToBodyAngularVelocity<double>(pt.x.segment<3>(xi::kTheta)) *
                              xd.segment<3>(xi::kTheta);
    EXPECT_LT((w_from_rates - w_T).norm(), 1e-10);
    EXPECT_LT((p_dot - xd.segment<3>(xi::kP)).norm(), 1e-12);
  }
}

TEST(KinoCentroidalModel, ExactJacobianAndHessianMatchCentralDifferences) {
  std::mt19937 rng(4);
  const double Ts = 1.0 / 60.0, mu = 0.6;
  for (int trial = 0; trial < 10; ++trial) {
    const Point pt = RandomPoint(rng);
    StageVector s;
    s << pt.x, pt.u;
    StageJacobian J;
    StageHessian H;
    Model().StageJacobianAt(s, pt.feet, Ts, mu, J);
    Model().StageHessianAt(s, Ts, pt.lambda, H);
    StageJacobian J_fd;
    StageHessian H_fd;
    for (int i = 0; i < kNz; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(s(i)));
      StageVector sp = s, sm = s;
      sp(i) += h;
      sm(i) -= h;
      StageRows cp, cm;
      Model().StageRowsAt(sp, pt.x_next, pt.feet, Ts, mu, cp);
      Model().StageRowsAt(sm, pt.x_next, pt.feet, Ts, mu, cm);
      J_fd.col(i) = (cp - cm) / (2 * h);
      // ∇²(λᵀc) column i: central differences of the exact gradient Jᵀλ.
      StageJacobian Jp, Jm;
      Model().StageJacobianAt(sp, pt.feet, Ts, mu, Jp);
      Model().StageJacobianAt(sm, pt.feet, Ts, mu, Jm);
      H_fd.col(i) = (Jp.transpose() * pt.lambda - Jm.transpose() * pt.lambda) / (2 * h);
    }
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, J.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, H.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(KinoCentroidalConfig, ShippedFileLoadsAndSharesTheDecompositionNmpcsScheduleAndContactModel) {
  const KinoConfig k = LoadKinoConfig(DefaultKinoConfigPath());
  const NmpcConfig n = LoadNmpcConfig(DefaultNmpcConfigPath());
  EXPECT_EQ(k.horizon, n.horizon);
  EXPECT_DOUBLE_EQ(k.sampling_time, n.sampling_time);
  EXPECT_EQ(k.gait.type, n.gait.type);
  EXPECT_DOUBLE_EQ(k.gait.step_time, n.gait.step_time);
  EXPECT_DOUBLE_EQ(k.gait.start_time, n.gait.start_time);
  EXPECT_DOUBLE_EQ(k.friction_coefficient, n.friction_coefficient);
  EXPECT_DOUBLE_EQ(k.min_normal_force, n.min_normal_force);
  EXPECT_DOUBLE_EQ(k.max_normal_force, n.max_normal_force);
  EXPECT_DOUBLE_EQ(k.foothold.feedback_gain, n.foothold.feedback_gain);
  EXPECT_DOUBLE_EQ(k.foothold.max_offset, n.foothold.max_offset);
  EXPECT_EQ(k.ipopt.max_iterations, n.ipopt.max_iterations);
  // The defaults in the header are the shipped values.
  const KinoConfig d;
  EXPECT_EQ(k.weights.Q_p, d.weights.Q_p);
  EXPECT_EQ(k.weights.R_qd, d.weights.R_qd);
  EXPECT_EQ(k.arm_pd.kp, d.arm_pd.kp);
  EXPECT_EQ(k.arm_pd.kd, d.arm_pd.kd);
}

TEST(KinoCentroidalConfig, ErrorsNameTheKeyPathAndTheExpectation) {
  try {
    ParseKinoConfig("arm_pd:\n  kp: [1, 2, 3]\n", "test.yaml");
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("arm_pd.kp"), std::string::npos) << what;
    EXPECT_NE(what.find("4 numbers"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseKinoConfig("weights:\n  base:\n    Q_w: [1, 2, 3]\n", "test.yaml"), config::ConfigError);
  EXPECT_THROW(ParseKinoConfig("weights:\n  arm:\n    R_qd: [1, 0, 1, 1]\n", "test.yaml"),
               config::ConfigError);
}

}  // namespace
}  // namespace locomanip::mpc::kinocentroidal
