// Primal-dual interior-point NMPC solver with a Riccati Newton step: the math is in riccati_solver.hpp.
#include "locomanip/mpc/riccati_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "locomanip/mpc/deadline_predictor.hpp"

namespace locomanip::mpc {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

constexpr uint8_t kFixed = 1, kLower = 2, kUpper = 4;
constexpr int kEqRows = kNumDynamicsRows + kNumHolonomicRows;  // 38
constexpr int kRowsPerStage = kNumStageRows;                   // 54
constexpr double kKappaSigma = 1e10;                           // Ipopt's kappa_sigma
constexpr double kSmax = 100.0;                                // Ipopt's s_max
constexpr double kArmijo = 1e-4;
constexpr double kRho = 0.1;
constexpr int kMaxBacktracks = 30;
constexpr int kFr = kNumFrictionRowsPerFoot;  // 4
// Each foot's friction rows are linear in its own force only (stage.cpp): J_I is block diagonal, 4 × 3 per foot.
inline auto FootFrictionBlock(const StageJacobian& J, int l) noexcept {
  return J.block<kFr, 3>(kEqRows + kFr * l, kNx + ui::kF + 3 * l);
}

inline bool Finite(double v) {
  return std::isfinite(v);
}

}  // namespace

struct RiccatiNmpcSolver::Impl {
  NmpcProblem& P;
  RiccatiSettings set;
  Dims d;
  int N, nv, nc;

  // Iterate and step (full-length vectors in the problem's layout).
  Eigen::VectorXd z, zt, dz, lo, up, grad, c, ct, rlo, rup;
  Eigen::VectorXd s, st, ds, lam, lam_plus, dlam;  // s, ds: rows (inequality rows only used)
  Eigen::VectorXd zL, zU, dzL, dzU, rd;
  std::vector<uint8_t> vkind;  // per variable: kFixed | kLower | kUpper
  std::vector<uint8_t> rineq;  // per row: 1 for an active inequality row (finite upper bound)
  std::vector<uint8_t>
      recentre;  // per variable: warm start repaired (RepairContactSwitches), multipliers centred
  std::vector<StageJacobian> J;
  std::vector<StageJacobian> J_factored;  // the stage Jacobians in the current factorisation (simplified steps)
  StageHessian W;  // one stage's Lagrangian Hessian, copied into the recursion's Q, S, R as it is evaluated
  StateVector W_N;
  StageRows rows_tmp;
  RiccatiRecursion rec;
  Solution cold;
  Stats stats;
  DeadlinePredictor predictor;  // the time cap (deadline_predictor.hpp)
  double f = 0.0;
  double delta_last = 0.0;
  double nu = 1.0;
  int n_compl = 0;

  Impl(NmpcProblem& p, const RiccatiSettings& st_)
      : P(p),
        set(st_),
        d(p.dims()),
        N(d.N),
        nv(d.num_variables()),
        nc(d.num_constraints()),
        rec(d.N),
        cold(d) {
    for (Eigen::VectorXd* v : {&z, &zt, &dz, &lo, &up, &grad, &zL, &zU, &dzL, &dzU, &rd}) v->setZero(nv);
    for (Eigen::VectorXd* v : {&c, &ct, &rlo, &rup, &s, &st, &ds, &lam, &lam_plus, &dlam}) v->setZero(nc);
    vkind.assign(nv, 0);
    rineq.assign(nc, 0);
    recentre.assign(nv, 0);
    J.resize(N);
    J_factored.resize(N);
    for (auto& j : J) j.setZero();
    for (auto& j : J_factored) j.setZero();
    W.setZero();
    W_N.setZero();
    rows_tmp.setZero();
    // The structure of A = −∂c_dyn/∂x and B = −∂c_dyn/∂u: the problem's structural stage-Jacobian pattern
    // (the one Ipopt's sparse Jacobian relies on; a problem test asserts entries outside it are exactly
    // zero).
    RiccatiRecursion::StateMask a_mask = RiccatiRecursion::StateMask::Zero();
    RiccatiRecursion::StateInputMask b_mask = RiccatiRecursion::StateInputMask::Zero();
    for (const auto& [r, col] : p.stage_jacobian_pattern()) {
      if (r >= kNx) continue;
      if (col < kNx)
        a_mask(r, col) = 1;
      else
        b_mask(r, col - kNx) = 1;
    }
    rec.SetStructure(a_mask, b_mask);
  }

  // ---- problem data ----
  void LoadBounds() noexcept {
    P.VariableBounds(lo.data(), up.data());
    P.ConstraintBounds(rlo.data(), rup.data());
    for (int i = 0; i < nv; ++i) {
      uint8_t k = 0;
      if (lo(i) == up(i)) {
        k = kFixed;
      } else {
        if (lo(i) > -1e19) k |= kLower;
        if (up(i) < 1e19) k |= kUpper;
      }
      vkind[i] = k;
    }
    n_compl = 0;
    for (int i = 0; i < nv; ++i) n_compl += ((vkind[i] & kLower) ? 1 : 0) + ((vkind[i] & kUpper) ? 1 : 0);
    for (int k = 0; k < N; ++k) {
      const int o = d.row_offset(k);
      for (int r = kEqRows; r < kRowsPerStage; ++r) {
        rineq[o + r] = rup(o + r) < 1e19 ? 1 : 0;
        n_compl += rineq[o + r];
      }
    }
  }

  // f, ∇f, c and the stage Jacobians at z. have_values: f and c are already those of z (the accepted trial
  // point of the line search, evaluated there at the same z), only the derivatives are new.
  void EvaluateAll(bool have_values) noexcept {
    if (!have_values) {
      f = P.EvalObjective(z.data());
      for (int k = 0; k < N; ++k) {
        P.EvalStageConstraints(k, z.data(), rows_tmp);
        c.segment<kRowsPerStage>(d.row_offset(k)) = rows_tmp;
      }
    }
    P.EvalObjectiveGradient(z.data(), grad.data());
    for (int k = 0; k < N; ++k) P.EvalStageJacobian(k, z.data(), J[k]);
  }

  // Primal infeasibility θ (ℓ1 and ∞) of (constraint values cc, slacks ss).
  void Infeasibility(const Eigen::VectorXd& cc, const Eigen::VectorXd& ss, double& l1,
                     double& linf) const noexcept {
    l1 = 0.0;
    linf = 0.0;
    for (int k = 0; k < N; ++k) {
      const int o = d.row_offset(k);
      for (int r = 0; r < kEqRows; ++r) {
        const double a = std::abs(cc(o + r));
        l1 += a;
        linf = std::max(linf, a);
      }
      for (int r = kEqRows; r < kRowsPerStage; ++r) {
        if (!rineq[o + r]) continue;
        const double a = std::abs(cc(o + r) + ss(o + r) - rup(o + r));
        l1 += a;
        linf = std::max(linf, a);
      }
    }
  }

  double BarrierSum(const Eigen::VectorXd& zz, const Eigen::VectorXd& ss) const noexcept {
    double b = 0.0;
    for (int i = 0; i < nc; ++i)
      if (rineq[i]) b += std::log(ss(i));
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kLower) b += std::log(zz(i) - lo(i));
      if (vkind[i] & kUpper) b += std::log(up(i) - zz(i));
    }
    return b;
  }

  double AverageComplementarity() const noexcept {
    if (n_compl == 0) return 0.0;
    double sum = 0.0;
    for (int i = 0; i < nc; ++i)
      if (rineq[i]) sum += s(i) * lam(i);
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kLower) sum += (z(i) - lo(i)) * zL(i);
      if (vkind[i] & kUpper) sum += (up(i) - z(i)) * zU(i);
    }
    return sum / n_compl;
  }

  // Dual residual ∇f + Jᵀλ − z_L + z_U (fixed variables: without the bound multipliers) into rd.
  void DualResidual() noexcept {
    rd = grad;
    for (int k = 0; k < N; ++k) {
      const int o = d.row_offset(k);
      // Equality rows dense; the friction rows by their 4 × 3 foot blocks.
      rd.segment<kNz>(d.x_offset(k)).noalias() += J[k].topRows<kEqRows>().transpose() * lam.segment<kEqRows>(o);
      for (int l = 0; l < kNumFeet; ++l)
        rd.segment<3>(d.x_offset(k) + kNx + ui::kF + 3 * l).noalias() +=
            FootFrictionBlock(J[k], l).transpose().lazyProduct(lam.segment<kFr>(o + kEqRows + kFr * l));
      rd.segment<kNx>(d.x_offset(k + 1)) += lam.segment<kNx>(o);
    }
    for (int i = 0; i < nv; ++i)
      if (!(vkind[i] & kFixed)) rd(i) += -zL(i) + zU(i);
  }

  // Scaled KKT error (Ipopt's E_0); fills stats.
  double KktError() noexcept {
    DualResidual();
    double dual = 0.0, compl_ = 0.0, l1 = 0.0, linf = 0.0;
    double sum_mult = 0.0, sum_bound = 0.0;
    int n_mult = 0, n_free = 0;
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kFixed) continue;
      ++n_free;
      dual = std::max(dual, std::abs(rd(i)));
      if (vkind[i] & kLower) {
        compl_ = std::max(compl_, (z(i) - lo(i)) * zL(i));
        sum_bound += std::abs(zL(i));
      }
      if (vkind[i] & kUpper) {
        compl_ = std::max(compl_, (up(i) - z(i)) * zU(i));
        sum_bound += std::abs(zU(i));
      }
    }
    for (int k = 0; k < N; ++k) {
      const int o = d.row_offset(k);
      for (int r = 0; r < kRowsPerStage; ++r) {
        if (r < kEqRows || rineq[o + r]) {
          sum_mult += std::abs(lam(o + r));
          ++n_mult;
        }
        if (r >= kEqRows && rineq[o + r]) {
          compl_ = std::max(compl_, s(o + r) * lam(o + r));
          sum_bound += std::abs(lam(o + r));
        }
      }
    }
    Infeasibility(c, s, l1, linf);
    const double sd = std::max(kSmax, (sum_mult + sum_bound) / std::max(1, n_mult + n_free)) / kSmax;
    const double sc = std::max(kSmax, sum_bound / std::max(1, n_compl)) / kSmax;
    stats.dual_infeasibility = dual;
    stats.complementarity = compl_;
    stats.primal_infeasibility = linf;
    stats.kkt_error = std::max({dual / sd, linf, compl_ / sc});
    if (stats.history_size < Stats::kHistory)
      stats.history[stats.history_size++] = {stats.kkt_error, dual, linf, compl_};
    return stats.kkt_error;
  }

  bool Converged() const noexcept {
    return stats.kkt_error <= set.tolerance && stats.primal_infeasibility <= set.constraint_tolerance &&
           stats.dual_infeasibility <= 1.0 && stats.complementarity <= 1e-4;
  }

  // ---- the Newton system ----
  // Stage k's Lagrangian Hessian W_k at the current iterate into the recursion's Q, S, R (c_I is linear: λ_I
  // does not enter). The recursion's stage data is the only copy kept: the stage Hessians are not needed again
  // (a retry with a larger δ adds the difference, Curvature reads the recursion's matrices), which keeps
  // 8 × 23 KB out of the solver's working set.
  void LoadHessian() noexcept {
    for (int k = 0; k < N; ++k) {
      rows_tmp = lam.segment<kRowsPerStage>(d.row_offset(k));
      P.EvalStageHessian(k, z.data(), 1.0, rows_tmp, W);
      RiccatiStage& q = rec.stage(k);
      q.Q = W.topLeftCorner<kNx, kNx>();
      q.S = W.bottomLeftCorner<kNu, kNx>();
      q.R = W.bottomRightCorner<kNu, kNu>();
    }
    W_N = P.TerminalHessianDiagonal(1.0);
  }

  // Matrices of the Riccati QP (after LoadHessian, once per Hessian): W + δ1 + barrier terms, fixed inputs
  // removed.
  void BuildMatrices(double delta) noexcept {
    for (int k = 0; k < N; ++k) {
      RiccatiStage& q = rec.stage(k);
      const int xo = d.x_offset(k), uo = d.u_offset(k), ro = d.row_offset(k);
      for (int i = 0; i < kNx; ++i) {
        double diag = delta;
        if (vkind[xo + i] & kLower) diag += zL(xo + i) / (z(xo + i) - lo(xo + i));
        if (vkind[xo + i] & kUpper) diag += zU(xo + i) / (up(xo + i) - z(xo + i));
        q.Q(i, i) += diag;
      }
      for (int i = 0; i < kNu; ++i) {
        double diag = delta;
        if (vkind[uo + i] & kLower) diag += zL(uo + i) / (z(uo + i) - lo(uo + i));
        if (vkind[uo + i] & kUpper) diag += zU(uo + i) / (up(uo + i) - z(uo + i));
        q.R(i, i) += diag;
      }
      // Friction rows: J_IᵀΣ_IJ_I, block diagonal (one 3 × 3 block per foot; a dense 16 × 12 product went
      // through Eigen's general matrix kernel).
      for (int l = 0; l < kNumFeet; ++l) {
        Eigen::Matrix<double, kFr, 3> G = FootFrictionBlock(J[k], l);
        for (int r = 0; r < kFr; ++r) {
          const int row = ro + kEqRows + kFr * l + r;
          const double sig = rineq[row] ? lam(row) / s(row) : 0.0;
          G.row(r) *= std::sqrt(sig);
        }
        q.R.block<3, 3>(3 * l, 3 * l).noalias() += G.transpose().lazyProduct(G);
      }
      q.A = -J[k].block<kNx, kNx>(0, 0);
      q.B = -J[k].block<kNx, kNu>(0, kNx);
      q.C = J[k].block<kNh, kNx>(kNumDynamicsRows, 0);
      q.D = J[k].block<kNh, kNu>(kNumDynamicsRows, kNx);
      for (int i = 0; i < kNu; ++i) {
        if (!(vkind[uo + i] & kFixed)) continue;
        q.R.row(i).setZero();
        q.R.col(i).setZero();
        q.R(i, i) = 1.0;
        q.S.row(i).setZero();
        q.B.col(i).setZero();
        q.D.col(i).setZero();
      }
    }
    RiccatiTerminal& t = rec.terminal();
    t.Q = W_N.asDiagonal();
    const int xo = d.x_offset(N);
    for (int i = 0; i < kNx; ++i) {
      double diag = delta;
      if (vkind[xo + i] & kLower) diag += zL(xo + i) / (z(xo + i) - lo(xo + i));
      if (vkind[xo + i] & kUpper) diag += zU(xo + i) / (up(xo + i) - z(xo + i));
      t.Q(i, i) += diag;
    }
  }

  // The matrices of BuildMatrices(δ) become those of BuildMatrices(δ + increment) (an inertia-correction retry):
  // δ sits on every diagonal entry but those of the fixed inputs.
  void AddRegularization(double increment) noexcept {
    for (int k = 0; k < N; ++k) {
      RiccatiStage& q = rec.stage(k);
      const int uo = d.u_offset(k);
      q.Q.diagonal().array() += increment;
      for (int i = 0; i < kNu; ++i)
        if (!(vkind[uo + i] & kFixed)) q.R(i, i) += increment;
    }
    rec.terminal().Q.diagonal().array() += increment;
  }

  // Barrier gradient entry of variable i at barrier μ.
  double BarrierGradient(int i, double mu) const noexcept {
    double g = grad(i);
    if (vkind[i] & kLower) g -= mu / (z(i) - lo(i));
    if (vkind[i] & kUpper) g += mu / (up(i) - z(i));
    return g;
  }

  // simplified: the factorisation is of an earlier iterate (J_factored); the step is then the simplified Newton
  // step K(z_f) Δ = −F(z), whose stationarity rows need ∇f + J(z)ᵀλ + J_fᵀ(λ⁺ − λ): the solve yields λ⁺ against
  // J_f, so (J − J_f)ᵀλ (equality rows; the friction rows are linear) is added to the gradient.
  void BuildVectors(double mu, bool simplified) noexcept {
    for (int k = 0; k < N; ++k) {
      RiccatiStage& q = rec.stage(k);
      const int xo = d.x_offset(k), uo = d.u_offset(k), ro = d.row_offset(k);
      for (int i = 0; i < kNx; ++i) q.q(i) = BarrierGradient(xo + i, mu);
      for (int i = 0; i < kNu; ++i) q.r(i) = BarrierGradient(uo + i, mu);
      if (simplified) {
        StageVector jt_lambda;
        jt_lambda.noalias() = (J[k].topRows<kEqRows>() - J_factored[k].topRows<kEqRows>()).transpose() *
                              lam.segment<kEqRows>(ro);
        q.q += jt_lambda.head<kNx>();
        q.r += jt_lambda.tail<kNu>();
      }
      Eigen::Matrix<double, kNumFrictionRows, 1> v;
      for (int r = 0; r < kNumFrictionRows; ++r) {
        const int row = ro + kEqRows + r;
        if (!rineq[row]) {
          v(r) = 0.0;
          continue;
        }
        const double rI = c(row) + s(row) - rup(row);
        v(r) = mu / s(row) + lam(row) / s(row) * rI;
      }
      for (int l = 0; l < kNumFeet; ++l)
        q.r.segment<3>(3 * l).noalias() +=
            FootFrictionBlock(J[k], l).transpose().lazyProduct(v.segment<kFr>(kFr * l));
      for (int i = 0; i < kNu; ++i)
        if (vkind[uo + i] & kFixed) q.r(i) = 0.0;
      q.b = -c.segment<kNx>(ro);
      q.e = c.segment<kNh>(ro + kNumDynamicsRows);
    }
    RiccatiTerminal& t = rec.terminal();
    const int xo = d.x_offset(N);
    for (int i = 0; i < kNx; ++i) t.q(i) = BarrierGradient(xo + i, mu);
  }

  // Collect the step of the last rec.Solve at barrier μ: dz, lam_plus, ds, dlam (inequality rows), dzL, dzU.
  void CollectStep(double mu) noexcept {
    for (int k = 0; k < N; ++k) {
      dz.segment<kNx>(d.x_offset(k)) = rec.dx(k);
      dz.segment<kNu>(d.u_offset(k)) = rec.du(k);
      const int ro = d.row_offset(k);
      lam_plus.segment<kNx>(ro) = rec.pi(k);
      lam_plus.segment<kNh>(ro + kNumDynamicsRows) = rec.eta(k);
      Eigen::Matrix<double, kNumFrictionRows, 1> JIdz;
      for (int l = 0; l < kNumFeet; ++l)
        JIdz.segment<kFr>(kFr * l).noalias() =
            FootFrictionBlock(J[k], l).lazyProduct(rec.du(k).segment<3>(3 * l));
      for (int r = 0; r < kNumFrictionRows; ++r) {
        const int row = ro + kEqRows + r;
        if (!rineq[row]) {
          ds(row) = 0.0;
          dlam(row) = 0.0;
          lam_plus(row) = 0.0;
          continue;
        }
        const double rI = c(row) + s(row) - rup(row);
        ds(row) = -rI - JIdz(r);
        dlam(row) = (mu - s(row) * lam(row) - lam(row) * ds(row)) / s(row);
      }
    }
    dz.segment<kNx>(d.x_offset(N)) = rec.dx(N);
    for (int i = 0; i < nv; ++i) {
      dzL(i) = (vkind[i] & kLower) ? (mu - (z(i) - lo(i)) * zL(i) - zL(i) * dz(i)) / (z(i) - lo(i)) : 0.0;
      dzU(i) = (vkind[i] & kUpper) ? (mu - (up(i) - z(i)) * zU(i) + zU(i) * dz(i)) / (up(i) - z(i)) : 0.0;
    }
  }

  // Largest α ≤ 1 with v + αΔv ≥ (1 − τ) v for the primal (s, z − lo, up − z) and dual (λ_I, z_L, z_U) parts.
  void FractionToBoundary(double tau, double& ap, double& ad) const noexcept {
    ap = 1.0;
    ad = 1.0;
    auto lim = [tau](double v, double dv, double& a) {
      if (dv < 0.0) a = std::min(a, -tau * v / dv);
    };
    for (int i = 0; i < nc; ++i) {
      if (!rineq[i]) continue;
      lim(s(i), ds(i), ap);
      lim(lam(i), dlam(i), ad);
    }
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kLower) {
        lim(z(i) - lo(i), dz(i), ap);
        lim(zL(i), dzL(i), ad);
      }
      if (vkind[i] & kUpper) {
        lim(up(i) - z(i), -dz(i), ap);
        lim(zU(i), dzU(i), ad);
      }
    }
  }

  double ComplementarityAfter(double ap, double ad) const noexcept {
    if (n_compl == 0) return 0.0;
    double sum = 0.0;
    for (int i = 0; i < nc; ++i)
      if (rineq[i]) sum += (s(i) + ap * ds(i)) * (lam(i) + ad * dlam(i));
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kLower) sum += (z(i) + ap * dz(i) - lo(i)) * (zL(i) + ad * dzL(i));
      if (vkind[i] & kUpper) sum += (up(i) - z(i) - ap * dz(i)) * (zU(i) + ad * dzU(i));
    }
    return sum / n_compl;
  }

  // pᵀ W̃ p of the current step: W + δ and the barrier terms of the bounds on Δz, Σ_I on Δs. The recursion's
  // matrices hold W + δ + Σ_L + Σ_U + J_IᵀΣ_IJ_I of the factorisation in use (fixed inputs removed; their Δ is
  // 0), so pᵀW̃p = Δzᵀ(that)Δz − Σ σ_I (J_IΔz)² + Σ σ_I Δs².
  double Curvature() const noexcept {
    double q = 0.0;
    for (int k = 0; k < N; ++k) {
      const RiccatiStage& st = rec.stage(k);
      const auto px = dz.segment<kNx>(d.x_offset(k));
      const auto pu = dz.segment<kNu>(d.u_offset(k));
      InputVector Spx;
      Spx.noalias() = st.S * px;
      q += px.dot(st.Q * px) + 2.0 * pu.dot(Spx) + pu.dot(st.R * pu);
      const int ro = d.row_offset(k);
      for (int l = 0; l < kNumFeet; ++l) {
        const Eigen::Matrix<double, kFr, 1> JIdz = FootFrictionBlock(J[k], l).lazyProduct(pu.segment<3>(3 * l));
        for (int r = 0; r < kFr; ++r) {
          const int row = ro + kEqRows + kFr * l + r;
          if (rineq[row]) q += lam(row) / s(row) * (ds(row) * ds(row) - JIdz(r) * JIdz(r));
        }
      }
    }
    const auto pN = dz.segment<kNx>(d.x_offset(N));
    q += pN.dot(rec.terminal().Q * pN);
    return q;
  }

  // ---- initial point ----
  void Initialize(const Solution* warm) noexcept {
    const bool use_warm = set.warm_start && UsableWarmStart(warm);
    const double push = use_warm ? set.warm_start_bound_push : 1e-2;
    const double mpush = use_warm ? set.warm_start_mult_bound_push : 0.0;
    const double mu0 = use_warm ? set.mu_init : set.cold_mu_init;
    if (use_warm) {
      z = warm->z;
      lam = warm->lambda;
      zL = warm->z_L;
      zU = warm->z_U;
    } else {
      P.ColdStartGuess(z.data());
      lam.setZero();
      zL.setZero();
      zU.setZero();
    }
    if (!z.allFinite()) P.ColdStartGuess(z.data());
    if (!lam.allFinite()) lam.setZero();
    if (!zL.allFinite()) zL.setZero();
    if (!zU.allFinite()) zU.setZero();
    z.head<kNx>() = P.initial_state();
    std::fill(recentre.begin(), recentre.end(), uint8_t{0});
    if (use_warm) RepairContactSwitches();
    for (int i = 0; i < nv; ++i) {
      const uint8_t k = vkind[i];
      if (k & kFixed) {
        z(i) = lo(i);
        zL(i) = zU(i) = 0.0;
        continue;
      }
      if ((k & kLower) && (k & kUpper)) {
        // Ipopt's push: p = min(κ max(1, |bound|), κ (up − lo)).
        const double pl = std::min(push * std::max(1.0, std::abs(lo(i))), push * (up(i) - lo(i)));
        const double pu = std::min(push * std::max(1.0, std::abs(up(i))), push * (up(i) - lo(i)));
        z(i) = std::clamp(z(i), lo(i) + pl, up(i) - pu);
      } else if (k & kLower) {
        z(i) = std::max(z(i), lo(i) + push * std::max(1.0, std::abs(lo(i))));
      } else if (k & kUpper) {
        z(i) = std::min(z(i), up(i) - push * std::max(1.0, std::abs(up(i))));
      }
      const bool centre = !use_warm || recentre[i];
      if (k & kLower)
        zL(i) = centre ? mu0 / (z(i) - lo(i)) : std::max(zL(i), mpush);
      else
        zL(i) = 0.0;
      if (k & kUpper)
        zU(i) = centre ? mu0 / (up(i) - z(i)) : std::max(zU(i), mpush);
      else
        zU(i) = 0.0;
    }
    P.EvalConstraints(z.data(), c.data());
    for (int i = 0; i < nc; ++i) {
      if (!rineq[i]) {
        s(i) = 0.0;
        const int r = i % kRowsPerStage;
        if (r >= kEqRows) lam(i) = 0.0;
        continue;
      }
      s(i) = std::max(rup(i) - c(i), push * std::max(1.0, std::abs(rup(i))));
      const int foot = (i % kRowsPerStage - kEqRows) / kNumFrictionRowsPerFoot;
      const bool centre = !use_warm || recentre[d.u_offset(i / kRowsPerStage) + 3 * foot + 2];
      lam(i) = centre ? mu0 / s(i) : std::max(lam(i), mpush);
    }
  }

  // The shifted warm start repeats the last stage's input, and every stage inherits the contact forces of the
  // stage after it: when the contact set of a stage differs from the one its warm-start forces were computed
  // for (a foot with force that is now in swing, or a stance foot without force, i.e. one that was in swing),
  // the forces are infeasible for this problem (bounds fix the first to 0 and push the second to f_min with
  // multipliers ~0). Measured (bench --trace): such a cycle took 8–10 iterations and ~10 line-search
  // backtracks against 3 and 0. Repair: keep the stage's total warm-start contact force (the SRB's linear
  // momentum plan) and share it equally among the stance feet, and start those feet's bound and friction
  // multipliers centred (μ₀/slack) instead of at the warm value. Any stage with the same contact set as its
  // warm start is left as it is.
  void RepairContactSwitches() noexcept {
    const double f_min = P.config().min_normal_force;
    for (int k = 0; k < N; ++k) {
      const int uo = d.u_offset(k);
      const ContactMask& contact = P.stage(k).contact;
      Vec3 total = Vec3::Zero();
      bool changed = false;
      int stance = 0;
      for (int l = 0; l < kNumFeet; ++l) {
        const Vec3 f = z.segment<3>(uo + 3 * l);
        total += f;
        stance += contact[l] ? 1 : 0;
        changed = changed || (contact[l] ? f.z() < f_min : !f.isZero(0.0));
      }
      if (!changed || stance == 0) continue;
      for (int l = 0; l < kNumFeet; ++l) {
        const int o = uo + 3 * l;
        if (!contact[l]) continue;  // fixed to 0 below
        z.segment<3>(o) = total / stance;
        for (int j = 0; j < 3; ++j) recentre[o + j] = 1;
      }
    }
  }

  void WriteOut(Solution& out) noexcept {
    out.z = z;
    out.lambda = lam;
    out.z_L = zL;
    out.z_U = zU;
    // Fixed variables: their bound multipliers close the dual residual (as a parameter's would).
    DualResidual();
    for (int i = 0; i < nv; ++i) {
      if (!(vkind[i] & kFixed)) continue;
      out.z_L(i) = std::max(rd(i), 0.0);
      out.z_U(i) = std::max(-rd(i), 0.0);
    }
    out.has_duals = true;
  }

  // ---- the steps of one Solve (in the order it calls them) ----
  using Phase = Stats::Phase;

  // Wall time by phase (Stats::phase_ms): the time since the last mark goes to the phase marked.
  struct PhaseTimer {
    Stats& stats;
    Clock::time_point last;
    void Mark(Phase p) noexcept {
      const auto t = Clock::now();
      stats.phase_ms[p] += Ms(t - last);
      last = t;
    }
  };

  // The time and number of the problem's evaluations in one solve (SolveInfo::eval_ms, eval_calls).
  struct EvalCounter {
    double ms = 0.0;
    int calls = 0;
    void Add(Clock::time_point since) noexcept {
      ms += Ms(Clock::now() - since);
      ++calls;
    }
  };

  // What one iteration of Solve hands to the next.
  struct LoopState {
    int iter = 0;
    double mu = 0.0;
    bool have_values = true;  // f, c of the current z are known (from Initialize or the line search)
    bool factorization_valid = false, last_simplified = false;  // simplified Newton steps: UseSimplifiedStep
    double last_alpha = 0.0, last_kkt_error = 0.0;
  };

  // After EvaluateAll: whether the iteration ends here, and with which status (non-finite values, converged,
  // at the iteration cap, at the time cap). Computes E (KktError) on the way, which fills stats.
  bool Stop(const LoopState& ls, Clock::time_point t0, PhaseTimer& timer, SolveStatus& status) noexcept {
    if (!Finite(f) || !grad.allFinite() || !c.allFinite()) {
      status = SolveStatus::kNonFinite;
      return true;
    }
    KktError();
    timer.Mark(Phase::kKktError);
    if (Converged()) {
      status = SolveStatus::kConverged;
      return true;
    }
    if (ls.iter >= set.max_iterations) {
      status = SolveStatus::kIterationCapped;
      return true;
    }
    if (set.deadline_ms > 0.0) {
      // Time cap (deadline_predictor.hpp); at least one iteration always runs.
      const double elapsed = Ms(Clock::now() - t0);
      if (predictor.StopBeforeNext(elapsed, ls.iter, set.deadline_ms - set.time_cap_margin_ms,
                                   set.time_model) &&
          ls.iter > 0) {
        status = SolveStatus::kTimeCapped;
        return true;
      }
    }
    return false;
  }

  // Simplified Newton step (settings.simplified_newton_below, riccati_solver.hpp): keep the factorisation of
  // the last iterate when it is converging fast, i.e. the last step was a full one, the barrier parameter is
  // at its floor (the slack/bound terms Σ of the factorisation are near their final values: with μ still
  // falling they change by large factors and the step is poor, measured), E is already small, the last
  // simplified step (if it was one) cut E tenfold, and this is not the last iteration allowed (that one
  // gets the exact step).
  bool UseSimplifiedStep(const LoopState& ls, double mu_min) const noexcept {
    return set.simplified_newton_below > 0.0 && ls.factorization_valid && ls.last_alpha == 1.0 &&
           ls.mu <= mu_min && stats.kkt_error < set.simplified_newton_below &&
           (!ls.last_simplified || stats.kkt_error < 0.1 * ls.last_kkt_error) &&
           ls.iter + 1 < set.max_iterations;
  }

  // The exact Newton system at the current iterate, factorised: the Lagrangian Hessian blocks, then the
  // inertia correction (Ipopt's rule: δ = 0 first, then from the last successful value, growing until the
  // reduced Hessians are positive definite). false: no δ gave a factorisation.
  bool FactorizeNewtonSystem(PhaseTimer& timer, EvalCounter& evals) noexcept {
    const auto th = Clock::now();
    LoadHessian();
    evals.Add(th);
    timer.Mark(Phase::kHessian);
    double delta = 0.0;
    bool factored = false;
    double applied = 0.0;  // the δ the recursion's matrices hold
    for (int attempt = 0; attempt < 40; ++attempt) {
      if (attempt == 0)
        BuildMatrices(delta);
      else
        AddRegularization(delta - applied);
      applied = delta;
      timer.Mark(Phase::kBuildMatrices);
      ++stats.riccati_factorizations;
      const RiccatiRecursion::Result r = rec.Factorize(/*first_state_fixed=*/true);  // x_0 = x̂: Δx_0 = 0
      timer.Mark(Phase::kFactorize);
      stats.householder_stages += rec.householder_stages();
      if (r == RiccatiRecursion::Result::kOk) {
        factored = true;
        break;
      }
      if (r == RiccatiRecursion::Result::kRankDeficient) break;
      if (delta == 0.0) {
        delta = delta_last == 0.0 ? 1e-4 : std::max(1e-20, delta_last / 3.0);
      } else {
        delta *= delta_last == 0.0 ? 100.0 : 8.0;
      }
      if (delta > 1e40) break;
    }
    if (!factored) return false;
    if (delta > 0.0) delta_last = delta;
    stats.regularization = delta;
    // The Jacobians of this factorisation, for the simplified steps that reuse it (BuildVectors).
    if (set.simplified_newton_below > 0.0)
      for (int k = 0; k < N; ++k) J_factored[k].topRows<kEqRows>() = J[k].topRows<kEqRows>();
    return true;
  }

  // Step of the factorised system at barrier μ (x_0 is fixed: Δx_0 = 0) into dz, lam_plus, ds, dlam, dzL,
  // dzU.
  void NewtonStep(double mu, bool simplified) noexcept {
    const StateVector dx0 = StateVector::Zero();
    BuildVectors(mu, simplified);
    rec.Solve(dx0);
    CollectStep(mu);
  }

  // Barrier parameter: Mehrotra probing (affine step with μ = 0, same factorisation). Once μ has reached its
  // floor μ_min and the step taken with it was a full one, μ stays there without a probe: near the solution
  // the probe's μ is the floor anyway (measured, bench nmpc: 99 % of the iterations after the first), and
  // the corrector with μ = μ_min ≈ 0 is then the affine step itself. A step cut short by the fraction to
  // the boundary (α < 1) brings the probe back.
  double BarrierParameter(const LoopState& ls, double mu_min, double mu_cap, bool simplified) noexcept {
    const double mu_avg = AverageComplementarity();
    if (ls.iter > 0 && ls.mu <= mu_min && ls.last_alpha == 1.0) {
      ++stats.probes_skipped;
      return mu_min;
    }
    if (n_compl == 0) return 0.0;
    NewtonStep(0.0, simplified);
    double ap = 1.0, ad = 1.0;
    FractionToBoundary(1.0, ap, ad);
    const double mu_aff = ComplementarityAfter(ap, ad);
    const double sigma = mu_avg > 0.0 ? std::min(1.0, std::pow(std::max(mu_aff, 0.0) / mu_avg, 3.0)) : 0.0;
    return std::clamp(sigma * mu_avg, mu_min, std::max(mu_min, mu_cap));
  }

  bool StepFinite() const noexcept {
    return dz.allFinite() && lam_plus.allFinite() && dlam.allFinite() && dzL.allFinite() && dzU.allFinite();
  }

  // The ℓ1 merit function φ = f − μ Σ log(slacks) + ν θ₁ at the current iterate (phi0) and its directional
  // derivative along the step (Dphi). ν is first raised so that the step, with its curvature, decreases φ
  // enough. false: ν would pass 1e14 (the problem looks infeasible).
  bool Merit(double mu, double& phi0, double& Dphi) noexcept {
    double th1 = 0.0, thinf = 0.0;
    Infeasibility(c, s, th1, thinf);
    double Db = grad.dot(dz);
    for (int i = 0; i < nc; ++i)
      if (rineq[i]) Db -= mu * ds(i) / s(i);
    for (int i = 0; i < nv; ++i) {
      if (vkind[i] & kLower) Db -= mu * dz(i) / (z(i) - lo(i));
      if (vkind[i] & kUpper) Db += mu * dz(i) / (up(i) - z(i));
    }
    if (th1 > 0.0) {
      const double curv = std::max(0.0, Curvature());
      const double nu_trial = (Db + 0.5 * curv) / ((1.0 - kRho) * th1);
      if (nu < nu_trial) nu = nu_trial + 1.0;
    }
    if (nu > 1e14) return false;
    phi0 = f - mu * BarrierSum(z, s) + nu * th1;
    Dphi = Db - nu * th1;
    return true;
  }

  // Backtracking line search on the merit function from α = alpha (the fraction to the boundary), halving
  // until the Armijo condition holds: the accepted trial point (zt, st, ct; its objective in f_trial) and α
  // in alpha. false: none within kMaxBacktracks halvings.
  bool LineSearch(double mu, double phi0, double Dphi, double& alpha, double& f_trial,
                  EvalCounter& evals) noexcept {
    for (int bt = 0; bt <= kMaxBacktracks; ++bt) {
      zt = z + alpha * dz;
      st = s + alpha * ds;
      const auto tl = Clock::now();
      const double ft = P.EvalObjective(zt.data());
      P.EvalConstraints(zt.data(), ct.data());
      evals.Add(tl);
      if (Finite(ft) && ct.allFinite()) {
        double t1 = 0.0, tinf = 0.0;
        Infeasibility(ct, st, t1, tinf);
        const double phit = ft - mu * BarrierSum(zt, st) + nu * t1;
        const double slack = 1e-12 * std::max(1.0, std::abs(phi0));  // rounding of φ near a stationary point
        if (Finite(phit) && phit <= phi0 + kArmijo * alpha * std::min(Dphi, 0.0) + slack) {
          f_trial = ft;
          return true;
        }
      }
      alpha *= 0.5;
      ++stats.line_search_backtracks;
    }
    return false;
  }

  // The accepted trial point becomes the iterate (its f and c with it); the multipliers take their steps: the
  // inequality and bound ones by the dual fraction to the boundary ad (the bound ones kept within a factor
  // κ_Σ of μ / slack, Ipopt's safeguard), the equality ones by the primal α towards λ⁺.
  void AcceptStep(double alpha, double ad, double mu, double f_trial) noexcept {
    z.swap(zt);
    s.swap(st);
    c.swap(ct);
    f = f_trial;
    for (int i = 0; i < nc; ++i) {
      if (rineq[i]) {
        lam(i) += ad * dlam(i);
      } else {
        lam(i) += alpha * (lam_plus(i) - lam(i));
      }
    }
    for (int i = 0; i < nv; ++i) {
      const uint8_t k = vkind[i];
      if (k & kLower) {
        const double dl = z(i) - lo(i);
        zL(i) = std::clamp(zL(i) + ad * dzL(i), mu / (kKappaSigma * dl), kKappaSigma * mu / dl);
      }
      if (k & kUpper) {
        const double du = up(i) - z(i);
        zU(i) = std::clamp(zU(i) + ad * dzU(i), mu / (kKappaSigma * du), kKappaSigma * mu / du);
      }
    }
  }

  // The solution and its SolveInfo (but the times) after the iteration ended with status.
  void Finish(Solution& out, SolveStatus status, int iter, const EvalCounter& evals) noexcept {
    WriteOut(out);
    SolveInfo& info = out.info;
    info.iterations = iter;
    info.eval_ms = evals.ms;
    info.eval_calls = evals.calls;
    info.objective = f;
    info.status = status;
    info.solver_code = static_cast<int>(status);
    if (!out.z.allFinite() || !out.lambda.allFinite() || !std::isfinite(info.objective)) {
      // Cannot happen by construction (only finite points are accepted); never publish non-finite values
      // anyway.
      info.status = SolveStatus::kNonFinite;
      P.ColdStartGuess(out.z.data());
      out.lambda.setZero();
      out.z_L.setZero();
      out.z_U.setZero();
      out.has_duals = false;
    } else {
      const NmpcProblem::Residuals r = P.EvalResiduals(out.z.data());
      RecordViolation(std::max({r.dynamics, r.holonomic, r.friction, r.bounds, 0.0}), r.phi,
                      set.max_constraint_violation, info);
    }
  }
};

RiccatiNmpcSolver::RiccatiNmpcSolver(NmpcProblem& problem, const RiccatiSettings& settings)
    : impl_(std::make_unique<Impl>(problem, settings)) {}
RiccatiNmpcSolver::~RiccatiNmpcSolver() = default;

void RiccatiNmpcSolver::set_max_iterations(int n) noexcept {
  impl_->set.max_iterations = n;
}
void RiccatiNmpcSolver::set_deadline_ms(double ms) noexcept {
  impl_->set.deadline_ms = ms;
}
void RiccatiNmpcSolver::set_tolerance(double tol, double constraint_tol) noexcept {
  impl_->set.tolerance = tol;
  impl_->set.constraint_tolerance = constraint_tol;
}
const RiccatiSettings& RiccatiNmpcSolver::settings() const noexcept {
  return impl_->set;
}
const RiccatiNmpcSolver::Stats& RiccatiNmpcSolver::last_stats() const noexcept {
  return impl_->stats;
}
const RiccatiRecursion& RiccatiNmpcSolver::recursion() const noexcept {
  return impl_->rec;
}

// One interior-point solve: Impl's steps above, one iteration per pass of the loop. The iteration ends on
// convergence, a cap (iterations, time) or a failure; the solution is written out in every case.
const SolveInfo& RiccatiNmpcSolver::Solve(const Solution* warm, Solution& out) noexcept {
  using Phase = Impl::Phase;
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  m.predictor.BeginSolve();
  out.info = SolveInfo{};
  m.stats = Stats{};
  m.LoadBounds();
  const bool use_warm = m.set.warm_start && warm != nullptr && warm->has_duals && warm->info.valid;
  m.Initialize(warm);
  const double mu_cap = use_warm ? m.set.mu_init : m.set.cold_mu_init;
  const double mu_min = std::min(1e-11, 1e-2 * m.set.tolerance);  // Ipopt's mu_min
  m.nu = 1.0;
  Impl::EvalCounter evals;
  SolveStatus status = SolveStatus::kIterationCapped;
  Impl::LoopState ls;
  ls.mu = mu_cap;
  m.f = m.P.EvalObjective(m.z.data());  // Initialize evaluated c at the initial z
  Impl::PhaseTimer timer{m.stats, t0};
  timer.Mark(Phase::kSetup);
  for (;;) {
    const auto te = Clock::now();
    m.EvaluateAll(ls.have_values);
    evals.Add(te);
    timer.Mark(Phase::kEvaluation);
    if (m.Stop(ls, t0, timer, status)) break;
    const bool simplified = m.UseSimplifiedStep(ls, mu_min);
    ls.last_simplified = simplified;
    ls.last_kkt_error = m.stats.kkt_error;
    if (simplified) {
      ++m.stats.simplified_newton_steps;
    } else {
      if (!m.FactorizeNewtonSystem(timer, evals)) {
        status = SolveStatus::kNumericalFailure;
        break;
      }
      ls.factorization_valid = true;
    }
    ls.mu = m.BarrierParameter(ls, mu_min, mu_cap, simplified);
    const double mu = ls.mu;
    m.stats.mu = mu;
    timer.Mark(Phase::kProbe);
    m.NewtonStep(mu, simplified);  // the corrector
    timer.Mark(Phase::kCorrector);
    if (!m.StepFinite()) {
      status = SolveStatus::kNumericalFailure;
      break;
    }
    const double tau = std::max(0.99, 1.0 - mu);
    double ap = 1.0, ad = 1.0;
    m.FractionToBoundary(tau, ap, ad);
    double phi0 = 0.0, Dphi = 0.0;
    if (!m.Merit(mu, phi0, Dphi)) {
      status = SolveStatus::kInfeasible;
      break;
    }
    double alpha = ap, f_trial = 0.0;
    if (!m.LineSearch(mu, phi0, Dphi, alpha, f_trial, evals)) {
      status = SolveStatus::kNumericalFailure;
      break;
    }
    ls.last_alpha = alpha;
    m.AcceptStep(alpha, ad, mu, f_trial);
    ls.have_values = true;  // the trial point's f and c are the iterate's
    ++ls.iter;
    timer.Mark(Phase::kLineSearch);
  }
  m.Finish(out, status, ls.iter, evals);
  SolveInfo& info = out.info;
  timer.Mark(Phase::kFinish);
  const double wall_ms = Ms(Clock::now() - t0);
  m.predictor.EndSolve(wall_ms);  // learns only after a measured time cap (deadline_predictor.hpp)
  info.solve_ms = m.set.time_model.enabled ? m.set.time_model.Ms(info.iterations) : wall_ms;
  FinishSolveInfo(m.set.deadline_ms, info);
  return info;
}

}  // namespace locomanip::mpc
