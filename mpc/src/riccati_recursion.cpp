// The Riccati recursion of riccati_recursion.hpp (the math and both null-space bases are written out there).
#include "locomanip/mpc/riccati_recursion.hpp"

#include <Eigen/QR>
#include <cassert>
#include <cmath>

namespace locomanip::mpc {

namespace {
// Below this reciprocal condition number (1-norm) of D_λ the stage uses the orthogonal (Householder) basis: the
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
    w.Tl.setZero();
    w.Linv.setZero();
    w.LinvT.setZero();
    w.Y.setZero();
    w.Z.setZero();
    w.RD.setIdentity();
  }
}

namespace {

// out.col(c) = Σ_{n ∈ [ptr[c], ptr[c+1])} v[n] · in.col(row[n]) for every column c of out: one
// sparse-times-dense product, column by column, with the column sum held in a local (registers) instead of
// read-modify-writing out once per nonzero.
template <typename Out, typename In, std::size_t NR, std::size_t NP>
inline void SparseColumnCombine(const In& in, const std::array<uint8_t, NR>& row,
                                const std::array<double, NR>& v, const std::array<uint16_t, NP>& ptr,
                                Out& out) noexcept {
  using Column = Eigen::Matrix<double, In::RowsAtCompileTime, 1>;
  for (int c = 0; c + 1 < static_cast<int>(NP); ++c) {
    Column acc = Column::Zero();
    for (int n = ptr[c]; n < ptr[c + 1]; ++n) acc.noalias() += v[n] * in.col(row[n]);
    out.col(c) = acc;
  }
}

// Ĥ = L Lᵀ, then L⁻ᵀ and L⁻¹, for a fixed n, every step an AXPY of whole n-columns (fixed size, vectorised):
// Eigen's LLT with a scalar triangular inverse took ≈ 2.3 µs per 16 × 16 stage (timed, session 7), a third of
// it for the inverse's dependent scalar chains. Right-looking Cholesky: column k of the working copy A is
// masked to its rows ≥ k (the rows above hold partial updates that belong to the upper triangle), scaled, and
// subtracted from the later columns. Returns false when a pivot is not positive and finite (Ĥ is then not
// positive definite). L⁻¹ by rows (stored as the columns of L⁻ᵀ): row k = (e_kᵀ − Σ_{i<k} L_ki row i) / L_kk.
template <int n>
inline bool CholeskyAndInverse(Eigen::Matrix<double, n, n> A, Eigen::Matrix<double, n, n>& L,
                               Eigen::Matrix<double, n, n>& Linv, Eigen::Matrix<double, n, n>& LinvT) noexcept {
  using Column = Eigen::Matrix<double, n, 1>;
  for (int k = 0; k < n; ++k) {
    Column c = A.col(k);
    for (int r = 0; r < k; ++r) c(r) = 0.0;
    const double d2 = c(k);
    if (!(d2 > 0.0) || !std::isfinite(d2)) return false;
    c /= std::sqrt(d2);
    L.col(k) = c;
    c(k) = 0.0;
    for (int j = k + 1; j < n; ++j) A.col(j).noalias() -= c(j) * c;
  }
  LinvT.setIdentity();
  for (int k = 0; k < n; ++k) {
    LinvT.col(k) /= L(k, k);
    for (int i = k + 1; i < n; ++i) LinvT.col(i).noalias() -= L(i, k) * LinvT.col(k);
  }
  Linv = LinvT.transpose();
  return true;
}

// P −= VᵀV on and below the diagonal blocks only (blocks of 8 columns: 640 of the 1024 entries of the
// symmetric product); the caller mirrors the lower triangle.
template <int n, int m, int j = 0>
inline void SubtractGramLowerBlocks(const Eigen::Matrix<double, n, m>& VT,
                                    const Eigen::Matrix<double, m, n>& V, Eigen::Matrix<double, n, n>& P) noexcept {
  static_assert(n % 8 == 0);
  if constexpr (j < n / 8) {
    P.template block<n - 8 * j, 8>(8 * j, 8 * j).noalias() -=
        VT.template bottomRows<n - 8 * j>() * V.template middleCols<8>(8 * j);
    SubtractGramLowerBlocks<n, m, j + 1>(VT, V, P);
  }
}

// P's strictly upper triangle := its lower triangle (transposed).
template <int n>
inline void MirrorLowerTriangle(Eigen::Matrix<double, n, n>& P) noexcept {
  for (int c = 1; c < n; ++c)
    for (int r = 0; r < c; ++r) P(r, c) = P(c, r);
}

}  // namespace

void RiccatiRecursion::StageQuadratic(int k, bool skip_x, StateMatrix& Qxx) noexcept {
  const RiccatiStage& s = stages_[k];
  Work& w = work_[k];
  const StateMatrix& Pn = work_[k + 1].P;
  // AᵀP'A, BᵀP'A, BᵀP'B over the nonzeros of E = A − 1 and B (Pattern()), A = 1 + E.
  for (int c = 0; c < kNu; ++c)
    for (int n = b_ptr_[c]; n < b_ptr_[c + 1]; ++n) b_v_[n] = s.B(b_i_[n], c);
  SparseColumnCombine(Pn, b_i_, b_v_, b_ptr_, PB_);  // P'B
  PBt_ = PB_.transpose();
  SparseColumnCombine(PBt_, b_i_, b_v_, b_ptr_, w.Quu);  // BᵀP'B
  w.Quu += s.R;
  if (skip_x) return;
  for (int c = 0; c < kNx; ++c)
    for (int n = e_ptr_[c]; n < e_ptr_[c + 1]; ++n) e_v_[n] = s.A(e_i_[n], c) - (e_i_[n] == c ? 1.0 : 0.0);
  SparseColumnCombine(Pn, e_i_, e_v_, e_ptr_, PA_);  // P'E
  T1_ = PA_.transpose();                             // EᵀP'
  SparseColumnCombine(T1_, e_i_, e_v_, e_ptr_, X_);  // EᵀP'E
  Qxx = s.Q + Pn + PA_ + T1_ + X_;                   // Q + AᵀP'A
  // BᵀP'A = BᵀP' + BᵀP'E: the second term from (P'B)ᵀ already at hand, over E's nonzeros (119 × 22
  // multiply-adds instead of 169 × 32 for AᵀP' times B).
  SparseColumnCombine(PBt_, e_i_, e_v_, e_ptr_, BtPE_);  // BᵀP'E
  w.Qux = s.S + PBt_ + BtPE_;
}

void RiccatiRecursion::SetStructure(const StateMask& A_offdiagonal, const StateInputMask& B) noexcept {
  int n = 0;
  for (int j = 0; j < kNx; ++j) {
    e_off_ptr_[j] = static_cast<uint16_t>(n);
    for (int i = 0; i < kNx; ++i)
      if (i != j && A_offdiagonal(i, j)) e_off_i_[n++] = static_cast<uint8_t>(i);
  }
  e_off_ptr_[kNx] = static_cast<uint16_t>(n);
  nb_ = 0;
  for (int j = 0; j < kNu; ++j) {
    b_ptr_[j] = static_cast<uint16_t>(nb_);
    for (int i = 0; i < kNx; ++i)
      if (B(i, j)) b_i_[nb_++] = static_cast<uint8_t>(i);
  }
  b_ptr_[kNu] = static_cast<uint16_t>(nb_);
  have_structure_ = true;
}

void RiccatiRecursion::Pattern() noexcept {
  if (have_structure_) {
    // E = A − 1 off the diagonal is A's structure; its diagonal A_ii − 1 is checked in every stage.
    ne_ = 0;
    for (int j = 0; j < kNx; ++j) {
      e_ptr_[j] = static_cast<uint16_t>(ne_);
      bool diagonal = false;
      for (int k = 0; k < N_ && !diagonal; ++k)
        diagonal = stages_[k].A(j, j) != 1.0;  // NaN counts as nonzero
      int n = e_off_ptr_[j];
      for (; n < e_off_ptr_[j + 1] && e_off_i_[n] < j; ++n) e_i_[ne_++] = e_off_i_[n];
      if (diagonal) e_i_[ne_++] = static_cast<uint8_t>(j);
      for (; n < e_off_ptr_[j + 1]; ++n) e_i_[ne_++] = e_off_i_[n];
    }
    e_ptr_[kNx] = static_cast<uint16_t>(ne_);
    return;
  }
  // The union over the stages of the nonzeros of E = A − 1 and B (the NMPC's Euler dynamics: ~15 % and ~30 %,
  // the same structure at every stage). A stage's own zeros inside the union only add zero terms: exact for
  // any data. Σ|·| is zero exactly where every stage is zero (no cancellation; NaN and Inf count as nonzero).
  X_.setZero();
  PB_.setZero();
  for (int k = 0; k < N_; ++k) {
    X_ += (stages_[k].A - StateMatrix::Identity()).cwiseAbs();
    PB_ += stages_[k].B.cwiseAbs();
  }
  ne_ = 0;
  for (int j = 0; j < kNx; ++j) {
    e_ptr_[j] = static_cast<uint16_t>(ne_);
    for (int i = 0; i < kNx; ++i)
      if (X_(i, j) != 0.0) e_i_[ne_++] = static_cast<uint8_t>(i);
  }
  e_ptr_[kNx] = static_cast<uint16_t>(ne_);
  nb_ = 0;
  for (int j = 0; j < kNu; ++j) {
    b_ptr_[j] = static_cast<uint16_t>(nb_);
    for (int i = 0; i < kNx; ++i)
      if (PB_(i, j) != 0.0) b_i_[nb_++] = static_cast<uint8_t>(i);
  }
  b_ptr_[kNu] = static_cast<uint16_t>(nb_);
}

RiccatiRecursion::Result RiccatiRecursion::Factorize(bool first_state_fixed) noexcept {
  Pattern();
  failed_stage_ = -1;
  householder_stages_ = 0;
  first_state_fixed_ = first_state_fixed;
  work_[N_].P = terminal_.Q;
  StateMatrix Qxx;
  Eigen::Matrix<double, kNx, kNh> TlT;
  InputStateMatrix Qt;
  Eigen::Matrix<double, kNw, kNx> G, V, Kw;
  Eigen::Matrix<double, kNx, kNw> VT;
  Eigen::Matrix<double, kNw, kNw> Hr, HrlM, HrL;
  Eigen::Matrix<double, kNh, kNw> HllM;
  Eigen::Matrix<double, kNw, kNh> MT;
  StateMatrix Ysym;
  Eigen::Matrix<double, kNh, kNh> Dli;
  for (int k = N_ - 1; k >= 0; --k) {
    const RiccatiStage& s = stages_[k];
    Work& w = work_[k];
    const bool skip_x = first_state_fixed && k == 0;
    StageQuadratic(k, skip_x, Qxx);
    // (a) the pivot block D_λ = the last nh columns of D.
    w.lu.compute(s.D.rightCols<kNh>());
    // D_λ⁻¹ formed once (6 × 6): the products with D_w and C are then fixed-size, where the LU's solves with 16
    // and 32 right-hand sides went through Eigen's generic blocked triangular kernel. It also gives the
    // reciprocal condition number in the 1-norm exactly (Eigen's rcond() estimate cost more than the inverse);
    // a singular D_λ makes it non-finite or 0, which fails the test. Accuracy: D_λ is well conditioned on the
    // pivot path (rcond ≥ kPivotMinRcond, else the Householder basis); the dense-KKT tests bound the deviation.
    Dli = w.lu.inverse();
    const double rcond = 1.0 / (s.D.rightCols<kNh>().cwiseAbs().colwise().sum().maxCoeff() *
                                Dli.cwiseAbs().colwise().sum().maxCoeff());
    w.pivot = rcond >= kPivotMinRcond;  // false for NaN
    if (w.pivot) {
      w.M.noalias() = -(Dli * s.D.leftCols<kNw>());
      MT = w.M.transpose();  // materialised: a product with a column-major left factor vectorises
      // Ĥ = Q̄uu_ww + Q̄uu_wλ M + Mᵀ Q̄uu_λw + Mᵀ Q̄uu_λλ M.
      HrlM.noalias() = w.Quu.topRightCorner<kNw, kNh>() * w.M;
      HllM.noalias() = w.Quu.bottomRightCorner<kNh, kNh>() * w.M;
      Hr = w.Quu.topLeftCorner<kNw, kNw>() + HrlM + HrlM.transpose();
      Hr.noalias() += MT * HllM;
      if (!CholeskyAndInverse<kNw>(Hr, HrL, w.Linv, w.LinvT)) {
        failed_stage_ = k;
        return Result::kNotPositiveDefinite;
      }
      if (skip_x) continue;
      Eigen::Matrix<double, kNh, kNx>& Tl = w.Tl;  // T_λ, kept for p in Solve
      Tl.noalias() = -(Dli * s.C);
      // Q̄ux + Q̄uu T (T = [0; T_λ]) and G = Zᵀ(Q̄ux + Q̄uu T).
      Qt = w.Qux;
      Qt.noalias() += w.Quu.rightCols<kNh>() * Tl;
      G = Qt.topRows<kNw>();
      G.noalias() += MT * Qt.bottomRows<kNh>();
      // Whole products: the same time as products over the triangles' 4-row blocks (session 8, bench nmpc's
      // recursion timing: Factorize p50 143.9 µs whole, 143.7 µs by blocks), in one call each.
      V.noalias() = w.Linv * G;    // L⁻¹G
      Kw.noalias() = w.LinvT * V;  // Ĥ⁻¹G = L⁻ᵀ L⁻¹ G
      w.K.topRows<kNw>() = -Kw;               // K = T + Z K_w = [K_w; T_λ + M K_w]
      w.K.bottomRows<kNh>() = Tl;
      w.K.bottomRows<kNh>().noalias() -= w.M * Kw;
      // TᵀQ̄ux + Q̄uxᵀT + TᵀQ̄uuT = Ysym + Ysymᵀ with Ysym = T_λᵀ (Q̄ux,λ + ½ Q̄uu,λλ T_λ) = T_λᵀ ½(Q̄ux,λ + Qt_λ).
      Qt.bottomRows<kNh>() += w.Qux.bottomRows<kNh>();
      TlT = 0.5 * Tl.transpose();
      Ysym.noalias() = TlT * Qt.bottomRows<kNh>();
      // P = Q̄xx + Ysym + Ysymᵀ − VᵀV (VᵀV = GᵀĤ⁻¹G), formed on and below the diagonal, then mirrored (P is
      // symmetric: the upper triangle is the lower one's rounding-level twin).
      VT = V.transpose();
      w.P = Qxx + Ysym + Ysym.transpose();
      SubtractGramLowerBlocks(VT, V, w.P);
      MirrorLowerTriangle(w.P);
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
      Eigen::Matrix<double, kNw, 1> gw = g.head<kNw>();
      gw.noalias() += w.M.transpose() * g.tail<kNh>();
      const Eigen::Matrix<double, kNw, 1> kw = w.LinvT * (w.Linv * gw).eval();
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
    // p = q̄x + Q̄uxᵀk + KᵀQ̄uu k + Kᵀq̄u = q̄x + Q̄uxᵀk + Kᵀh, h = Q̄uu k + q̄u.
    w.p = s.q;
    w.p.noalias() += s.A.transpose() * v;
    w.p.noalias() += w.Qux.transpose() * w.k;
    if (w.pivot) {
      // K = T + Z K_w and Zᵀh = Zᵀ(q̄u + Q̄uu t) + Ĥ k_w = 0 (the definition of k_w), so Kᵀh = Tᵀh = T_λᵀ h_λ:
      // only h's nh pivot rows are needed (6 × 32 and 6 × 22 products instead of 22 × 32 and 22 × 22).
      EqVector hl = w.qu.tail<kNh>();
      hl.noalias() += w.Quu.bottomRows<kNh>() * w.k;
      w.p.noalias() += w.Tl.transpose() * hl;
    } else {
      InputVector h = w.qu;
      h.noalias() += w.Quu * w.k;
      w.p.noalias() += w.K.transpose() * h;
    }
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
    if (w.pivot) {
      // D_λᵀ η = −ρ_λ with P D_λ = L U: D_λᵀ = Uᵀ Lᵀ P, so Uᵀ y = −ρ_λ, Lᵀ z = y, η = Pᵀ z. Only ρ's nh
      // pivot rows are formed.
      EqVector y = -w.qu.tail<kNh>();
      if (!skip_x) y.noalias() -= w.Qux.bottomRows<kNh>() * dx_[k];
      y.noalias() -= w.Quu.bottomRows<kNh>() * du_[k];
      w.lu.matrixLU().triangularView<Eigen::Upper>().transpose().solveInPlace(y);
      w.lu.matrixLU().triangularView<Eigen::UnitLower>().transpose().solveInPlace(y);
      eta_[k] = w.lu.permutationP().transpose() * y;
    } else {
      InputVector rho = w.qu;
      if (!skip_x) rho.noalias() += w.Qux * dx_[k];
      rho.noalias() += w.Quu * du_[k];
      EqVector yr;
      yr.noalias() = -w.Y.transpose() * rho;
      eta_[k] = w.RD.triangularView<Eigen::Upper>().solve(yr);
    }
  }
}

}  // namespace locomanip::mpc
