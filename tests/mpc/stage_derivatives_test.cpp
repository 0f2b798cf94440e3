// Claims: the stage functions' exact Jacobian and Lagrangian Hessian match central finite differences block
// by block at seeded random points; the potential-based arm gravity equals model/'s RNEA gravity and its
// derivative equals model/'s automatic differentiation; the derivative evaluation does not allocate.
#include <gtest/gtest.h>

#include <Eigen/Core>  // before model/floating_arm_derivatives.hpp, which includes unsupported/Eigen/AutoDiff first

#include <random>
#include <vector>

#include "alloc_guard.hpp"
#include "locomanip/model/floating_arm_derivatives.hpp"
#include "mpc_test_support.hpp"

namespace locomanip::mpc {
namespace {

using test::MakeRandomStagePoint;
using test::Robot;

StageModel MakeStageModel() {
  return StageModel(MakeSrbConstants(Robot(), 1.0 / 60.0, 30.0, 30.0), Robot().arm);
}

const char* BlockName(int col) {
  if (col < kNx) {
    if (col < 3) return "p";
    if (col < 6) return "v";
    if (col < 9) return "theta";
    if (col < 12) return "omega";
    if (col < 15) return "p_b";
    if (col < 18) return "theta_b";
    if (col < 22) return "q_s";
    return "qdot_arm";
  }
  col -= kNx;
  if (col < 12) return "f_grf";
  if (col < 16) return "u_arm";
  if (col < 19) return "f_int";
  return "tau_int";
}
const char* RowName(int row) {
  if (row < 12) return "dyn_srb";
  if (row < 22) return "dyn_q_arm";
  if (row < 32) return "dyn_qdot_arm";
  if (row < 38) return "holonomic";
  return "friction";
}

// z = (x, u) → c(x, u, x_next).
StageRows Constraints(StageModel& m, const test::RandomStagePoint& s, const StageVector& z) {
  StageContext ctx{&s.feet, &s.D_inv, 0.6};
  StageRows c;
  m.EvalConstraints(z.head<kNx>(), z.tail<kNu>(), s.x_next, ctx, c);
  return c;
}

TEST(NmpcStageDerivatives, JacobianMatchesCentralDifferencesBlockByBlock) {
  StageModel m = MakeStageModel();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const test::RandomStagePoint s = MakeRandomStagePoint(rng);
    StageContext ctx{&s.feet, &s.D_inv, 0.6};
    StageJacobian J;
    m.EvalJacobian(s.x, s.u, ctx, J);
    StageVector z;
    z << s.x, s.u;
    for (int j = 0; j < kNz; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(z(j)));
      StageVector zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      const StageRows fd = (Constraints(m, s, zp) - Constraints(m, s, zm)) / (2.0 * h);
      for (int r = 0; r < kNumStageRows; ++r) {
        ASSERT_NEAR(J(r, j), fd(r), 1e-5 * (1.0 + std::abs(fd(r))))
            << "trial " << trial << " row " << r << " (" << RowName(r) << ") column " << j << " ("
            << BlockName(j) << ")";
      }
    }
  }
}

TEST(NmpcStageDerivatives, HessianMatchesDifferencesOfTheExactJacobian) {
  StageModel m = MakeStageModel();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const test::RandomStagePoint s = MakeRandomStagePoint(rng);
    StageContext ctx{&s.feet, &s.D_inv, 0.6};
    StageHessian H;
    m.EvalHessian(s.x, s.u, ctx, s.nu, H);
    ASSERT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + H.cwiseAbs().maxCoeff()));
    StageVector z;
    z << s.x, s.u;
    auto gradient = [&](const StageVector& zz) {
      StageJacobian J;
      m.EvalJacobian(zz.head<kNx>(), zz.tail<kNu>(), ctx, J);
      return StageVector(J.transpose() * s.nu);
    };
    for (int j = 0; j < kNz; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(z(j)));
      StageVector zp = z, zm = z;
      zp(j) += h;
      zm(j) -= h;
      const StageVector fd = (gradient(zp) - gradient(zm)) / (2.0 * h);
      for (int i = 0; i < kNz; ++i) {
        ASSERT_NEAR(H(i, j), fd(i), 2e-5 * (1.0 + std::abs(fd(i))))
            << "trial " << trial << " block (" << BlockName(i) << ", " << BlockName(j) << ") entry (" << i
            << ", " << j << ")";
      }
    }
  }
}

TEST(NmpcArmGravity, PotentialGradientEqualsModelRneaGravityAndItsAutodiffJacobian) {
  ArmGravity grav(Robot().arm);
  model::ArmData<double> data(Robot().arm);
  model::ArmGravityDerivative ad(Robot().arm);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ArmVector q;
    for (int i = 0; i < 10; ++i) q(i) = 2.0 * U(rng);
    q.segment<2>(3) *= 0.5;
    ArmVector G, G_ad;
    ArmMatrix dG, dG_ad;
    grav.Compute(q, G, dG);
    model::ComputeArmGravity(Robot().arm, data, q);
    ad.Compute(q, G_ad, dG_ad);
    EXPECT_LE((G - data.G).cwiseAbs().maxCoeff(), 1e-10)
        << "G " << G.transpose() << "\nmodel " << data.G.transpose();
    EXPECT_LE((dG - dG_ad).cwiseAbs().maxCoeff(), 1e-10) << dG << "\n\n" << dG_ad;
  }
}

// Compute remembers its recent results (the solvers evaluate a point's constraints, then its Jacobian and
// Hessian): a repeated q returns the bits a fresh object computes, for G, ∂G/∂q and the second derivative
// (formed from the remembered kinematics), across more distinct points than the cache holds.
TEST(NmpcArmGravity, RememberedResultsEqualFreshComputationsBitForBit) {
  ArmGravity cached(Robot().arm);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<ArmVector> points(100);
  for (ArmVector& q : points)
    for (int i = 0; i < 10; ++i) q(i) = U(rng);
  std::uniform_int_distribution<int> pick(0, 99);
  for (int n = 0; n < 2000; ++n) {
    const int i = n < 100 ? n : pick(rng);  // first every point once, then repeats near and far back
    ArmVector G, G_ref, rho = points[(i + 1) % 100];
    ArmMatrix dG, dG_ref, H;
    if (n % 7 == 0) {
      cached.Compute(points[i], rho, G, dG, H);
      ArmGravity fresh(Robot().arm);
      ArmMatrix H_ref;
      fresh.Compute(points[i], rho, G_ref, dG_ref, H_ref);
      ASSERT_TRUE(G == G_ref && dG == dG_ref && H == H_ref)
          << "second derivative, point " << i << " at call " << n;
    }
    cached.Compute(points[i], G, dG);
    ArmGravity fresh(Robot().arm);
    fresh.Compute(points[i], G_ref, dG_ref);
    ASSERT_TRUE(G == G_ref && dG == dG_ref) << "point " << i << " at call " << n;
  }
}

TEST(NmpcArmGravity, SecondDerivativeMatchesDifferencesOfTheJacobian) {
  ArmGravity grav(Robot().arm);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ArmVector q, rho;
    for (int i = 0; i < 10; ++i) {
      q(i) = 2.0 * U(rng);
      rho(i) = U(rng);
    }
    ArmVector G;
    ArmMatrix dG, H;
    grav.Compute(q, rho, G, dG, H);
    for (int j = 0; j < 10; ++j) {
      const double h = 1e-6;
      ArmVector qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      ArmMatrix dGp, dGm;
      grav.Compute(qp, G, dGp);
      grav.Compute(qm, G, dGm);
      const ArmVector fd = (dGp.transpose() * rho - dGm.transpose() * rho) / (2.0 * h);
      EXPECT_LE((H.col(j) - fd).cwiseAbs().maxCoeff(), 1e-6) << "column " << j;
    }
  }
}

TEST(NmpcStageDerivatives, EvaluationDoesNotAllocate) {
  StageModel m = MakeStageModel();
  std::mt19937 rng(13);
  const test::RandomStagePoint s = MakeRandomStagePoint(rng);
  StageContext ctx{&s.feet, &s.D_inv, 0.6};
  StageRows c;
  StageJacobian J;
  StageHessian H;
  m.EvalConstraints(s.x, s.u, s.x_next, ctx, c);
  locomanip::test::AllocationGuard guard;
  m.EvalConstraints(s.x, s.u, s.x_next, ctx, c);
  m.EvalJacobian(s.x, s.u, ctx, J);
  m.EvalHessian(s.x, s.u, ctx, s.nu, H);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace locomanip::mpc

namespace locomanip::mpc {
namespace {

// A core input (θ, ω, τ_c, f_int) with angles and rates in [−1, 1] and the couple and force at the scale of the
// robot's (×20 N·m, ×40 N).
CoreVector SampleCoreInput(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  CoreVector w;
  for (int i = 0; i < 12; ++i) w(i) = U(rng);
  w.segment<3>(6) *= 20.0;
  w.segment<3>(9) *= 40.0;
  return w;
}

TEST(NmpcSrbCore, GeneratedDerivativesEqualAutodiffOfTheTemplatedCore) {
  const SrbConstants c = MakeSrbConstants(test::Robot(), 1.0 / 60.0, 30.0, 30.0);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const CoreVector w = SampleCoreInput(rng);
    CoreVector mu, g1, g2;
    for (int i = 0; i < 12; ++i) mu(i) = U(rng);
    CoreMatrix H1, H2;
    SrbCoreLagrangianDerivatives(w, c, mu, g1, H1);
    SrbCoreLagrangianDerivativesAutodiff(w, c, mu, g2, H2);
    const double scale = 1.0 + H2.cwiseAbs().maxCoeff();
    EXPECT_LE((g1 - g2).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + g2.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_LE((H1 - H2).cwiseAbs().maxCoeff(), 1e-10 * scale) << "trial " << trial << "\n" << H1 - H2;
  }
}

}  // namespace
}  // namespace locomanip::mpc

namespace locomanip::mpc {
namespace {

// The generated value and Jacobian of the core (the stage Jacobian's route) against first-order forward mode
// on the templated core, over inputs sampled as for the Lagrangian derivatives above.
TEST(NmpcSrbCore, GeneratedJacobianEqualsAutodiffOfTheTemplatedCore) {
  const SrbConstants c = MakeSrbConstants(test::Robot(), 1.0 / 60.0, 30.0, 30.0);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 50; ++trial) {
    const CoreVector w = SampleCoreInput(rng);
    CoreVector o1, o2;
    CoreMatrix J1, J2;
    SrbCoreJacobian(w, c, o1, J1);
    SrbCoreJacobianAutodiff(w, c, o2, J2);
    EXPECT_LE((o1 - o2).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + o2.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_LE((J1 - J2).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + J2.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\n"
        << J1 - J2;
  }
}

}  // namespace
}  // namespace locomanip::mpc
