// The Riccati recursion of riccati_recursion.hpp (the math and both null-space bases are written out there).
#include "locomanip/mpc/riccati_recursion.hpp"

#include <Eigen/QR>
#include <cassert>
#include <cmath>

namespace locomanip::mpc {

namespace {
// Below this reciprocal condition estimate of D_λ the stage uses the orthogonal (Householder) basis: the
// pivot basis Z = [1; −D_λ⁻¹D_w] is exact for any invertible D_λ, but its rounding grows with cond(D_λ).
constexpr double kPivotMinRcond = 1e-10;
}  // namespace

RiccatiRecursion::RiccatiRecursion(int N)
    : N_(N),
      stages_(N),
      work_(N + 1),
      dx_(N + 1, StateVector::Zero()),
      pi_(N, StateVector::Zero()),
      du_(N, InputVector::Zero()),
      eta_(N, EqVector::Zero()) {
  for (Work& w : work_) {
    w.P.setZero();
    w.p.setZero();
    w.Qux.setZero();
    w.Quu.setZero();
    w.qu.setZero();
    w.K.setZero();
    w.k.setZero();
    w.M.setZero();
    w.Y.setZero();
    w.Z.setZero();
    w.RD.setIdentity();
  }
}

void RiccatiRecursion::StageQuadratic(int k, bool skip_x, StateMatrix& Qxx) noexcept {
  const RiccatiStage& s = stages_[k];
  Work& w = work_[k];
  const StateMatrix& Pn = work_[k + 1].P;
  // AᵀP'A, BᵀP'A, BᵀP'B as column AXPYs over the nonzeros of E = A − 1 and B (Pattern()).
  for (int n = 0; n < nb_; ++n) b_v_[n] = s.B(b_i_[n], b_j_[n]);
  const int nb = nb_;
  PB_.setZero();  // P'B
  for (int n = 0; n < nb; ++n) PB_.col(b_j_[n]) += b_v_[n] * Pn.col(b_i_[n]);
  PBt_ = PB_.transpose();
  w.Quu = s.R;
  for (int n = 0; n < nb; ++n) w.Quu.col(b_j_[n]) += b_v_[n] * PBt_.col(b_i_[n]);  // + BᵀP'B
  if (skip_x) return;
  for (int n = 0; n < ne_; ++n) e_v_[n] = s.A(e_i_[n], e_j_[n]) - (e_i_[n] == e_j_[n] ? 1.0 : 0.0);
  const int ne = ne_;
  PA_.setZero();  // P'E
  for (int n = 0; n < ne; ++n) PA_.col(e_j_[n]) += e_v_[n] * Pn.col(e_i_[n]);
  T1_ = PA_.transpose();  // EᵀP'
  X_.setZero();           // EᵀP'E
  for (int n = 0; n < ne; ++n) X_.col(e_j_[n]) += e_v_[n] * T1_.col(e_i_[n]);
  Qxx = s.Q + Pn + PA_ + T1_ + X_;  // Q + AᵀP'A
  Mt_ = Pn + T1_;                   // AᵀP'
  G_.setZero();                     // AᵀP'B
  for (int n = 0; n < nb; ++n) G_.col(b_j_[n]) += b_v_[n] * Mt_.col(b_i_[n]);
  w.Qux = s.S + G_.transpose();
}

void RiccatiRecursion::Pattern() noexcept {
  // The union over the stages of the nonzeros of E = A − 1 and B (the NMPC's Euler dynamics: ~15 % and ~30 %,
  // the same structure at every stage). A stage's own zeros inside the union only add zero AXPYs: exact for
  // any data. Σ|·| is zero exactly where every stage is zero (no cancellation; NaN and Inf count as nonzero).
  X_.setZero();
  PB_.setZero();
  for (int k = 0; k < N_; ++k) {
    X_ += (stages_[k].A - StateMatrix::Identity()).cwiseAbs();
    PB_ += stages_[k].B.cwiseAbs();
  }
  ne_ = 0;
  for (int j = 0; j < kNx; ++j)
    for (int i = 0; i < kNx; ++i)
      if (X_(i, j) != 0.0) {
        e_i_[ne_] = static_cast<uint8_t>(i);
        e_j_[ne_++] = static_cast<uint8_t>(j);
      }
  nb_ = 0;
  for (int j = 0; j < kNu; ++j)
    for (int i = 0; i < kNx; ++i)
      if (PB_(i, j) != 0.0) {
        b_i_[nb_] = static_cast<uint8_t>(i);
        b_j_[nb_++] = static_cast<uint8_t>(j);
      }
}

RiccatiRecursion::Result RiccatiRecursion::Factorize(bool first_state_fixed) noexcept {
  Pattern();
  failed_stage_ = -1;
  householder_stages_ = 0;
  first_state_fixed_ = first_state_fixed;
  work_[N_].P = terminal_.Q;
  StateMatrix Qxx;
  Eigen::Matrix<double, kNh, kNx> Tl;
  InputStateMatrix Qt;
  Eigen::Matrix<double, kNw, kNx> V, Kw;
  Eigen::Matrix<double, kNw, kNw> Hr, HrlM;
  Eigen::Matrix<double, kNh, kNw> HllM;
  StateMatrix Ysym;
  for (int k = N_ - 1; k >= 0; --k) {
    const RiccatiStage& s = stages_[k];
    Work& w = work_[k];
    const bool skip_x = first_state_fixed && k == 0;
    StageQuadratic(k, skip_x, Qxx);
    // (a) the pivot block D_λ = the last nh columns of D.
    w.lu.compute(s.D.rightCols<kNh>());
    w.pivot = w.lu.rcond() >= kPivotMinRcond;
    if (w.pivot) {
      w.M.noalias() = -w.lu.solve(s.D.leftCols<kNw>());
      // Ĥ = Q̄uu_ww + Q̄uu_wλ M + Mᵀ Q̄uu_λw + Mᵀ Q̄uu_λλ M.
      HrlM.noalias() = w.Quu.topRightCorner<kNw, kNh>().lazyProduct(w.M);
      HllM.noalias() = w.Quu.bottomRightCorner<kNh, kNh>().lazyProduct(w.M);
      Hr = w.Quu.topLeftCorner<kNw, kNw>() + HrlM + HrlM.transpose();
      Hr.noalias() += w.M.transpose().lazyProduct(HllM);
      w.llt.compute(Hr);
      if (w.llt.info() != Eigen::Success) {
        failed_stage_ = k;
        return Result::kNotPositiveDefinite;
      }
      if (skip_x) continue;
      Tl.noalias() = -w.lu.solve(s.C);
      // Q̄ux + Q̄uu T (T = [0; T_λ]) and G = Zᵀ(Q̄ux + Q̄uu T).
      Qt = w.Qux;
      Qt.noalias() += w.Quu.rightCols<kNh>().lazyProduct(Tl);
      V = Qt.topRows<kNw>();
      V.noalias() += w.M.transpose().lazyProduct(Qt.bottomRows<kNh>());
      w.llt.matrixL().solveInPlace(V);  // V = L⁻¹G
      Kw = V;
      w.llt.matrixU().solveInPlace(Kw);  // Ĥ⁻¹G
      w.K.topRows<kNw>() = -Kw;          // K = T + Z K_w = [K_w; T_λ + M K_w]
      w.K.bottomRows<kNh>() = Tl;
      w.K.bottomRows<kNh>().noalias() -= w.M.lazyProduct(Kw);
      // TᵀQ̄ux + Q̄uxᵀT + TᵀQ̄uuT = Ysym + Ysymᵀ with Ysym = T_λᵀ (Q̄ux,λ + ½ Q̄uu,λλ T_λ) = T_λᵀ ½(Q̄ux,λ + Qt_λ).
      Qt.bottomRows<kNh>() += w.Qux.bottomRows<kNh>();
      Ysym.noalias() = (0.5 * Tl.transpose()).lazyProduct(Qt.bottomRows<kNh>());
      w.P = Qxx + Ysym + Ysym.transpose();
      w.P.noalias() -= V.transpose().lazyProduct(V);
      w.P = 0.5 * (w.P + w.P.transpose()).eval();
      continue;
    }
    // (b) Householder basis of the null space of D.
    ++householder_stages_;
    Eigen::HouseholderQR<Eigen::Matrix<double, kNu, kNh>> qr(s.D.transpose());
    w.RD = qr.matrixQR().topLeftCorner<kNh, kNh>().triangularView<Eigen::Upper>();
    const double rmax = w.RD.diagonal().cwiseAbs().maxCoeff();
    if (!(rmax > 0.0) || !(w.RD.diagonal().cwiseAbs().minCoeff() > 1e-12 * rmax)) {
      failed_stage_ = k;
      return Result::kRankDeficient;
    }
    InputMatrix Qfull = InputMatrix::Identity();
    Qfull.applyOnTheLeft(qr.householderQ());
    w.Y = Qfull.leftCols<kNh>();
    w.Z = Qfull.rightCols<kNw>();
    Eigen::Matrix<double, kNw, kNu> ZtQuu;
    ZtQuu.noalias() = w.Z.transpose() * w.Quu;
    Hr.noalias() = ZtQuu * w.Z;
    w.llt.compute(Hr);
    if (w.llt.info() != Eigen::Success) {
      failed_stage_ = k;
      return Result::kNotPositiveDefinite;
    }
    if (skip_x) continue;
    // T = −Y R_D⁻ᵀ C.
    const Eigen::Matrix<double, kNh, kNx> RinvC = w.RD.transpose().triangularView<Eigen::Lower>().solve(s.C);
    InputStateMatrix T;
    T.noalias() = -w.Y * RinvC;
    Qt = w.Qux;
    Qt.noalias() += w.Quu * T;
    Kw.noalias() = w.Z.transpose() * Qt;
    w.llt.solveInPlace(Kw);
    w.K = T;
    w.K.noalias() -= w.Z * Kw;
    // P = Q̄xx + KᵀQ̄uuK + KᵀQ̄ux + Q̄uxᵀK = sym part of (Q̄xx + Kᵀ(Q̄uuK + 2Q̄ux)).
    InputStateMatrix QuuK;
    QuuK.noalias() = w.Quu * w.K;
    QuuK += 2.0 * w.Qux;
    w.P = Qxx;
    w.P.noalias() += w.K.transpose() * QuuK;
    w.P = 0.5 * (w.P + w.P.transpose()).eval();
  }
  return Result::kOk;
}

void RiccatiRecursion::Solve(const StateVector& dx0) noexcept {
  assert(!first_state_fixed_ || dx0.isZero(0.0));
  (void)dx0;
  work_[N_].p = terminal_.q;
  for (int k = N_ - 1; k >= 0; --k) {
    const RiccatiStage& s = stages_[k];
    Work& w = work_[k];
    const Work& n = work_[k + 1];
    const bool skip_x = first_state_fixed_ && k == 0;
    StateVector v = n.p;
    v.noalias() += n.P * s.b;  // P'b + p'
    w.qu = s.r;
    w.qu.noalias() += s.B.transpose() * v;
    if (w.pivot) {
      // t = [0; t_λ], t_λ = −D_λ⁻¹ e;  k_w = −Ĥ⁻¹ Zᵀ(q̄u + Q̄uu t);  k = [k_w; t_λ + M k_w].
      const EqVector tl = -w.lu.solve(s.e);
      InputVector g = w.qu;
      g.noalias() += w.Quu.rightCols<kNh>() * tl;
      Eigen::Matrix<double, kNw, 1> kw = g.head<kNw>();
      kw.noalias() += w.M.transpose() * g.tail<kNh>();
      w.llt.solveInPlace(kw);
      w.k.head<kNw>() = -kw;
      w.k.tail<kNh>() = tl;
      w.k.tail<kNh>().noalias() -= w.M * kw;
    } else {
      // t = −Y R_D⁻ᵀ e.
      const EqVector re = w.RD.transpose().triangularView<Eigen::Lower>().solve(s.e);
      InputVector t;
      t.noalias() = -w.Y * re;
      InputVector g = w.qu;
      g.noalias() += w.Quu * t;
      Eigen::Matrix<double, kNw, 1> kw;
      kw.noalias() = w.Z.transpose() * g;
      w.llt.solveInPlace(kw);
      w.k = t;
      w.k.noalias() -= w.Z * kw;
    }
    if (skip_x) continue;  // p_0 is never used
    // p = q̄x + Q̄uxᵀk + KᵀQ̄uu k + Kᵀq̄u = q̄x + Q̄uxᵀk + Kᵀ(Q̄uu k + q̄u).
    InputVector h = w.qu;
    h.noalias() += w.Quu * w.k;
    w.p = s.q;
    w.p.noalias() += s.A.transpose() * v;
    w.p.noalias() += w.Qux.transpose() * w.k;
    w.p.noalias() += w.K.transpose() * h;
  }
  dx_[0] = first_state_fixed_ ? StateVector::Zero() : dx0;
  for (int k = 0; k < N_; ++k) {
    const RiccatiStage& s = stages_[k];
    const Work& w = work_[k];
    const bool skip_x = first_state_fixed_ && k == 0;  // Δx_0 = 0: K_0 and Q̄ux,0 are not formed
    du_[k] = w.k;
    if (!skip_x) du_[k].noalias() += w.K * dx_[k];
    dx_[k + 1] = s.b;
    if (!skip_x) dx_[k + 1].noalias() += s.A * dx_[k];
    dx_[k + 1].noalias() += s.B * du_[k];
    pi_[k] = -work_[k + 1].p;
    pi_[k].noalias() -= work_[k + 1].P * dx_[k + 1];
    InputVector rho = w.qu;
    if (!skip_x) rho.noalias() += w.Qux * dx_[k];
    rho.noalias() += w.Quu * du_[k];
    if (w.pivot) {
      // D_λᵀ η = −ρ_λ with P D_λ = L U: D_λᵀ = Uᵀ Lᵀ P, so Uᵀ y = −ρ_λ, Lᵀ z = y, η = Pᵀ z.
      EqVector y = -rho.tail<kNh>();
      w.lu.matrixLU().triangularView<Eigen::Upper>().transpose().solveInPlace(y);
      w.lu.matrixLU().triangularView<Eigen::UnitLower>().transpose().solveInPlace(y);
      eta_[k] = w.lu.permutationP().transpose() * y;
    } else {
      EqVector yr;
      yr.noalias() = -w.Y.transpose() * rho;
      eta_[k] = w.RD.triangularView<Eigen::Upper>().solve(yr);
    }
  }
}

}  // namespace locomanip::mpc
