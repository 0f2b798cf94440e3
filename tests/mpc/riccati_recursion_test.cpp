// Claims: the Riccati recursion (mpc/riccati_recursion.hpp) solves the stage-wise equality-constrained QP
// exactly: its step and multipliers equal a dense direct solve of the same KKT system (seeded random data of
// the real sizes: N = 8, nx = 32, nu = 22, 6 stage equality rows), for several seeds and horizons; a reduced
// Hessian that is not positive definite is reported, not silently factored.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "locomanip/mpc/riccati_recursion.hpp"

namespace locomanip::mpc {
namespace {

template <int R, int C>
Eigen::Matrix<double, R, C> Random(std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = scale * U(rng);
  return m;
}

// Fills a recursion with random data; the stage Hessians are random symmetric with a positive-definite part,
// some stages indefinite in x (allowed: only the reduced Hessians in u must be positive definite).
void Fill(RiccatiRecursion& rec, std::mt19937& rng) {
  for (int k = 0; k < rec.horizon(); ++k) {
    RiccatiStage& s = rec.stage(k);
    const auto M = Random<kNz, kNz>(rng);
    Eigen::Matrix<double, kNz, kNz> H =
        M.transpose() * M / kNz + 0.1 * Eigen::Matrix<double, kNz, kNz>::Identity();
    if (k % 3 == 1) H.topLeftCorner<kNx, kNx>() -= 0.05 * StateMatrix::Identity();
    s.Q = H.topLeftCorner<kNx, kNx>();
    s.S = H.bottomLeftCorner<kNu, kNx>();
    s.R = H.bottomRightCorner<kNu, kNu>();
    s.q = Random<kNx, 1>(rng);
    s.r = Random<kNu, 1>(rng);
    s.A = StateMatrix::Identity() + Random<kNx, kNx>(rng, 0.1);
    s.B = Random<kNx, kNu>(rng, 0.3);
    s.b = Random<kNx, 1>(rng, 0.1);
    s.C = Random<kNh, kNx>(rng);
    s.D = Random<kNh, kNu>(rng);
    s.e = Random<kNh, 1>(rng, 0.1);
  }
  const auto M = Random<kNx, kNx>(rng);
  rec.terminal().Q = M.transpose() * M / kNx + StateMatrix::Identity();
  rec.terminal().q = Random<kNx, 1>(rng);
}

// Dense KKT over y = [x_0 u_0 x_1 … x_N], rows: x_0 = d_0, then per stage the dynamics and the stage
// equalities.
struct Dense {
  Eigen::VectorXd y, mult;
};
Dense DenseSolve(const RiccatiRecursion& rec, const StateVector& d0) {
  const int N = rec.horizon();
  const int n = (N + 1) * kNx + N * kNu;
  const int m = kNx + N * (kNx + kNh);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  auto xo = [](int k) { return k * kNz; };
  for (int k = 0; k < N; ++k) {
    const RiccatiStage& s = rec.stage(k);
    const int o = xo(k);
    K.block<kNx, kNx>(o, o) = s.Q;
    K.block<kNu, kNx>(o + kNx, o) = s.S;
    K.block<kNx, kNu>(o, o + kNx) = s.S.transpose();
    K.block<kNu, kNu>(o + kNx, o + kNx) = s.R;
    rhs.segment<kNx>(o) = -s.q;
    rhs.segment<kNu>(o + kNx) = -s.r;
  }
  K.block<kNx, kNx>(xo(N), xo(N)) = rec.terminal().Q;
  rhs.segment<kNx>(xo(N)) = -rec.terminal().q;
  // x_0 = d_0.
  int row = n;
  K.block<kNx, kNx>(row, 0).setIdentity();
  K.block<kNx, kNx>(0, row).setIdentity();
  rhs.segment<kNx>(row) = d0;
  row += kNx;
  for (int k = 0; k < N; ++k) {
    const RiccatiStage& s = rec.stage(k);
    // Δx_{k+1} − AΔx − BΔu = b  (multiplier π_k)
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(kNx, n);
    G.block<kNx, kNx>(0, xo(k + 1)).setIdentity();
    G.block<kNx, kNx>(0, xo(k)) = -s.A;
    G.block<kNx, kNu>(0, xo(k) + kNx) = -s.B;
    K.block(row, 0, kNx, n) = G;
    K.block(0, row, n, kNx) = G.transpose();
    rhs.segment<kNx>(row) = s.b;
    row += kNx;
    // CΔx + DΔu = −e  (multiplier η_k)
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(kNh, n);
    E.block<kNh, kNx>(0, xo(k)) = s.C;
    E.block<kNh, kNu>(0, xo(k) + kNx) = s.D;
    K.block(row, 0, kNh, n) = E;
    K.block(0, row, n, kNh) = E.transpose();
    rhs.segment<kNh>(row) = -s.e;
    row += kNh;
  }
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  return Dense{sol.head(n), sol.tail(m)};
}

TEST(RiccatiRecursion, StepAndMultipliersEqualADenseKktSolve) {
  for (int N : {1, 3, 8}) {
    for (uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
      std::mt19937 rng(seed * 100 + N);
      RiccatiRecursion rec(N);
      Fill(rec, rng);
      const StateVector d0 = Random<kNx, 1>(rng, 0.1);
      ASSERT_EQ(rec.Factorize(), RiccatiRecursion::Result::kOk) << "N " << N << " seed " << seed;
      rec.Solve(d0);
      const Dense ref = DenseSolve(rec, d0);
      double scale = ref.y.cwiseAbs().maxCoeff(), mscale = ref.mult.cwiseAbs().maxCoeff();
      double err = 0.0, merr = 0.0;
      for (int k = 0; k <= N; ++k)
        err = std::max(err, (rec.dx(k) - ref.y.segment<kNx>(k * kNz)).cwiseAbs().maxCoeff());
      for (int k = 0; k < N; ++k) {
        err = std::max(err, (rec.du(k) - ref.y.segment<kNu>(k * kNz + kNx)).cwiseAbs().maxCoeff());
        const int mo = kNx + k * (kNx + kNh);
        merr = std::max(merr, (rec.pi(k) - ref.mult.segment<kNx>(mo)).cwiseAbs().maxCoeff());
        merr = std::max(merr, (rec.eta(k) - ref.mult.segment<kNh>(mo + kNx)).cwiseAbs().maxCoeff());
      }
      EXPECT_LE(err, 1e-9 * scale) << "N " << N << " seed " << seed;
      EXPECT_LE(merr, 1e-9 * mscale) << "N " << N << " seed " << seed;
      // The stage equalities hold exactly for the step.
      for (int k = 0; k < N; ++k) {
        const RiccatiStage& s = rec.stage(k);
        EXPECT_LE((s.C * rec.dx(k) + s.D * rec.du(k) + s.e).cwiseAbs().maxCoeff(), 1e-10);
      }
    }
  }
}

// Largest deviation of the recursion's step and multipliers from the dense solve, relative to the dense
// solution.
struct Deviation {
  double step = 0.0, multipliers = 0.0;
};
Deviation CompareWithDense(const RiccatiRecursion& rec, const StateVector& d0) {
  const int N = rec.horizon();
  const Dense ref = DenseSolve(rec, d0);
  Deviation dev;
  for (int k = 0; k <= N; ++k)
    dev.step = std::max(dev.step, (rec.dx(k) - ref.y.segment<kNx>(k * kNz)).cwiseAbs().maxCoeff());
  for (int k = 0; k < N; ++k) {
    dev.step = std::max(dev.step, (rec.du(k) - ref.y.segment<kNu>(k * kNz + kNx)).cwiseAbs().maxCoeff());
    const int mo = kNx + k * (kNx + kNh);
    dev.multipliers =
        std::max(dev.multipliers, (rec.pi(k) - ref.mult.segment<kNx>(mo)).cwiseAbs().maxCoeff());
    dev.multipliers =
        std::max(dev.multipliers, (rec.eta(k) - ref.mult.segment<kNh>(mo + kNx)).cwiseAbs().maxCoeff());
  }
  dev.step /= ref.y.cwiseAbs().maxCoeff();
  dev.multipliers /= ref.mult.cwiseAbs().maxCoeff();
  return dev;
}

// With a declared structure (SetStructure: A off its diagonal and B, sparse, the same at every stage) the
// step is the dense solve's, including stages whose A has some diagonal entries exactly 1 and others not (the
// diagonal is checked at run time), and a declared superset of the nonzeros changes nothing.
TEST(RiccatiRecursion, DeclaredSparsityStructureGivesTheDenseStep) {
  for (uint32_t seed : {31u, 32u}) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution keep(0.2);
    RiccatiRecursion::StateMask a_mask = RiccatiRecursion::StateMask::Zero();
    RiccatiRecursion::StateInputMask b_mask = RiccatiRecursion::StateInputMask::Zero();
    for (int j = 0; j < kNx; ++j)
      for (int i = 0; i < kNx; ++i) a_mask(i, j) = i != j && keep(rng);
    for (int j = 0; j < kNu; ++j)
      for (int i = 0; i < kNx; ++i) b_mask(i, j) = keep(rng);
    RiccatiRecursion rec(8);
    Fill(rec, rng);
    for (int k = 0; k < 8; ++k) {
      RiccatiStage& s = rec.stage(k);
      for (int j = 0; j < kNx; ++j)
        for (int i = 0; i < kNx; ++i)
          if (i == j)
            s.A(i, i) = (i + k) % 3 == 0 ? 1.0 : s.A(i, i);  // some diagonals exactly 1
          else if (!a_mask(i, j))
            s.A(i, j) = 0.0;
      s.B = (b_mask.cast<double>().array() * s.B.array()).matrix();
    }
    // A superset: a few more declared entries than the data has.
    RiccatiRecursion::StateMask a_declared = a_mask;
    a_declared(0, 5) = a_declared(7, 2) = 1;
    const StateVector d0 = Random<kNx, 1>(rng, 0.1);
    rec.SetStructure(a_declared, b_mask);
    ASSERT_EQ(rec.Factorize(), RiccatiRecursion::Result::kOk) << "seed " << seed;
    rec.Solve(d0);
    const Deviation dev = CompareWithDense(rec, d0);
    EXPECT_LE(dev.step, 1e-9) << "seed " << seed;
    EXPECT_LE(dev.multipliers, 1e-9) << "seed " << seed;
  }
}

// The random D of Fill has an invertible last 6×6 block: every stage above took the pivot-block basis. A
// stage whose pivot block D_λ is singular while D still has full row rank takes the Householder basis, and
// the step is the same exact solution.
TEST(RiccatiRecursion, SingularPivotBlockFallsBackToTheOrthogonalBasisWithTheSameStep) {
  for (uint32_t seed : {21u, 22u, 23u}) {
    std::mt19937 rng(seed);
    RiccatiRecursion rec(8);
    Fill(rec, rng);
    ASSERT_EQ(rec.Factorize(), RiccatiRecursion::Result::kOk);
    EXPECT_EQ(rec.householder_stages(), 0);
    // D_λ = last 6 columns: make two of them equal (rank 5); the first 16 columns keep D at full row rank.
    rec.stage(3).D.col(kNu - 1) = rec.stage(3).D.col(kNu - 2);
    rec.stage(6).D.rightCols<kNh>().row(0).setZero();
    const StateVector d0 = Random<kNx, 1>(rng, 0.1);
    ASSERT_EQ(rec.Factorize(), RiccatiRecursion::Result::kOk) << "seed " << seed;
    EXPECT_EQ(rec.householder_stages(), 2);
    rec.Solve(d0);
    const Deviation dev = CompareWithDense(rec, d0);
    EXPECT_LE(dev.step, 1e-9) << "seed " << seed;
    EXPECT_LE(dev.multipliers, 1e-9) << "seed " << seed;
    for (int k = 0; k < 8; ++k) {
      const RiccatiStage& s = rec.stage(k);
      EXPECT_LE((s.C * rec.dx(k) + s.D * rec.du(k) + s.e).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

// The solver's x_0 is fixed (Δx_0 = 0): Factorize(true) leaves out P_0, K_0 and stage 0's x-part, and the
// step and multipliers are still the dense solution with d_0 = 0, for both bases at stage 0.
TEST(RiccatiRecursion, FixedFirstStateGivesTheSameStepWithoutStageZerosStatePart) {
  for (int N : {1, 3, 8}) {
    for (bool householder_first : {false, true}) {
      std::mt19937 rng(300 + N + (householder_first ? 50 : 0));
      RiccatiRecursion rec(N);
      Fill(rec, rng);
      if (householder_first) rec.stage(0).D.col(kNu - 1).setZero();
      ASSERT_EQ(rec.Factorize(/*first_state_fixed=*/true), RiccatiRecursion::Result::kOk);
      EXPECT_EQ(rec.householder_stages(), householder_first ? 1 : 0);
      rec.Solve(StateVector::Zero());
      const Deviation dev = CompareWithDense(rec, StateVector::Zero());
      EXPECT_LE(dev.step, 1e-9) << "N " << N;
      EXPECT_LE(dev.multipliers, 1e-9) << "N " << N;
    }
  }
}

TEST(RiccatiRecursion, OneFactorisationServesSeveralRightHandSides) {
  std::mt19937 rng(7);
  RiccatiRecursion rec(8);
  Fill(rec, rng);
  ASSERT_EQ(rec.Factorize(), RiccatiRecursion::Result::kOk);
  for (int trial = 0; trial < 3; ++trial) {
    for (int k = 0; k < 8; ++k) rec.stage(k).r = Random<kNu, 1>(rng);
    rec.terminal().q = Random<kNx, 1>(rng);
    rec.Solve(StateVector::Zero());
    const Dense ref = DenseSolve(rec, StateVector::Zero());
    double err = 0.0;
    for (int k = 0; k < 8; ++k)
      err = std::max(err, (rec.du(k) - ref.y.segment<kNu>(k * kNz + kNx)).cwiseAbs().maxCoeff());
    EXPECT_LE(err, 1e-9 * ref.y.cwiseAbs().maxCoeff());
  }
}

TEST(RiccatiRecursion, ReportsANonPositiveDefiniteReducedHessian) {
  std::mt19937 rng(11);
  RiccatiRecursion rec(8);
  Fill(rec, rng);
  rec.stage(5).R = -InputMatrix::Identity();
  EXPECT_EQ(rec.Factorize(), RiccatiRecursion::Result::kNotPositiveDefinite);
  EXPECT_EQ(rec.failed_stage(), 5);
  Fill(rec, rng);
  rec.stage(2).D.row(3) = rec.stage(2).D.row(1);
  EXPECT_EQ(rec.Factorize(), RiccatiRecursion::Result::kRankDeficient);
  EXPECT_EQ(rec.failed_stage(), 2);
}

}  // namespace
}  // namespace locomanip::mpc
