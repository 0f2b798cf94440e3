// Riccati recursion for the equality-constrained stage-wise QP that is the Newton step of the NMPC's
// interior-point solver (riccati_solver.hpp). Rao, Wright & Rawlings (1998); HPIPM (Frison & Diehl 2020),
// with stage equality constraints eliminated by a per-stage null-space projection.
//
// Notation (all blocks fixed-size: nx = 32, nu = 22, nh = 6 stage equality rows, nw = nu − nh = 16):
//
//   min  Σ_{k<N} ½ [Δx_k;Δu_k]ᵀ [Q_k S_kᵀ; S_k R_k] [Δx_k;Δu_k] + q_kᵀΔx_k + r_kᵀΔu_k  +  ½ Δx_Nᵀ Q_N Δx_N +
//   q_Nᵀ Δx_N s.t. Δx_0 = d_0                                   (given)
//        Δx_{k+1} = A_k Δx_k + B_k Δu_k + b_k           multiplier π_k   (row of c_k: x_{k+1} − f = 0 →
//        λ_dyn,k = π_k) C_k Δx_k + D_k Δu_k + e_k = 0                  multiplier η_k   (λ_hol,k = η_k)
//
// Lagrangian sign convention (Ipopt's): L = cost + Σ π_kᵀ(Δx_{k+1} − A_kΔx_k − B_kΔu_k − b_k) + Σ
// η_kᵀ(C_kΔx_k + D_kΔu_k + e_k).
//
// Backward pass, value function V_k(Δx) = ½ Δxᵀ P_k Δx + p_kᵀ Δx, P_N = Q_N, p_N = q_N; for k = N−1 … 0:
//   Q̄xx = Q + AᵀP'A,  Q̄ux = S + BᵀP'A,  Q̄uu = R + BᵀP'B,  q̄x = q + Aᵀ(P'b + p'),  q̄u = r + Bᵀ(P'b + p')
//   Every Δu with CΔx + DΔu + e = 0 is Δu = T Δx + t + Z w (w ∈ R^nw) for a basis Z of the null space of D
//   (nh × nu, full row rank required). Two exact choices of (T, t, Z), picked per stage:
//   (a) pivot block (the default): D = [D_w D_λ] with D_λ the LAST nh input columns (the NMPC's λ_int: the
//       holonomic rows are solved for the interaction wrench); when D_λ is well conditioned (LU, reciprocal
//       1-norm condition number ≥ 1e-10)
//         M = −D_λ⁻¹ D_w (nh × nw),  Z = [1; M],  T = [0; T_λ], T_λ = −D_λ⁻¹ C,  t = [0; −D_λ⁻¹ e]
//       so the products with Z and T touch only the nh pivot rows (nw·nw·nh instead of nw·nu·nu work);
//   (b) otherwise (D_λ singular or ill conditioned, D may still have full rank): Householder QR
//       Dᵀ = [Y Z] [R_D; 0], D Y = R_Dᵀ, D Z = 0, T = −Y R_D⁻ᵀ C, t = −Y R_D⁻ᵀ e.
//   Reduced Hessian Ĥ = Zᵀ Q̄uu Z (nw × nw) must be positive definite (Cholesky Ĥ = L Lᵀ; else the caller
//   regularises).  G = Zᵀ(Q̄ux + Q̄uu T),  w = K_w Δx + k_w,  K_w = −Ĥ⁻¹ G,  k_w = −Ĥ⁻¹ Zᵀ(q̄u + Q̄uu t)
//   Δu = K Δx + k,  K = T + Z K_w,  k = t + Z k_w
//   P = Q̄xx + TᵀQ̄ux + Q̄uxᵀT + TᵀQ̄uuT − Vᵀ V,  V = L⁻¹ G   (= Q̄xx + KᵀQ̄ux + Q̄uxᵀK + KᵀQ̄uuK, exact
//   substitution) p = q̄x + Q̄uxᵀk + Kᵀ(Q̄uu k + q̄u)  (= q̄x + Q̄uxᵀk + Tᵀ(Q̄uu k + q̄u): Zᵀ(Q̄uu k + q̄u) = 0)
// Forward pass: Δx_0 = d_0, Δu_k = K_kΔx_k + k_k, Δx_{k+1} = A_kΔx_k + B_kΔu_k + b_k;
//   π_k = −(P_{k+1}Δx_{k+1} + p_{k+1}) (stationarity in x_{k+1}),
//   ρ_k = Q̄uxΔx_k + Q̄uuΔu_k + q̄u, stationarity in u_k: ρ_k + Dᵀη_k = 0 (Zᵀρ_k = 0 by construction), so
//   η_k = −D_λ⁻ᵀ ρ_λ,k (the pivot rows of ρ) in case (a), η_k = −R_D⁻¹ Yᵀ ρ_k in case (b).
//
// The inertia of the KKT matrix is correct (positive definite on the null space of all equality constraints)
// iff every Ĥ_k is positive definite; Factorize reports the first stage where it is not.
//
// Factorize depends only on the matrices (Q, S, R, A, B, C, D, Q_N); Solve only on the vectors (q, r, b, e,
// q_N, d_0), so one factorisation serves several right-hand sides (the interior-point solver's predictor and
// corrector). Factorize(/*first_state_fixed=*/true) skips what only Δx_0 ≠ 0 needs (P_0, K_0 and stage 0's
// Q̄xx, Q̄ux): the NMPC's x_0 is fixed, its step is Δx_0 = 0; Solve must then be called with d_0 = 0.
//
// Cost per stage (counted, not measured): AᵀP'A, BᵀP'B and BᵀP'A = BᵀP' + (BᵀP')E as sparse-column sums over
// the nonzeros of A − 1 and B (union over the stages; the NMPC: 119 of 1024 and 169 of 704), then the
// pivot-block projection with D_λ⁻¹ formed once, L⁻¹G and L⁻ᵀ(L⁻¹G) as whole products and VᵀV on and
// below the diagonal blocks: ≈ 55 k multiply-adds per stage against ≈ 95 k with the Householder basis (dense
// 22 × 16 Z, 22 × 32 T). Measured on the NMPC's data (mpc/README.md): Factorize 0.77× the time of the
// Householder-only recursion before the triangular and symmetric products, which took 18 % of its
// instructions off again (callgrind, session 7); the triangular ones saved instructions but no time (session
// 8) and were dropped. The products go through Eigen's GEMM/GEMV kernels (operator*),
// not the coefficient-wise lazyProduct: 1.3–2.6× faster at these sizes on the build VM (a one-off
// micro-benchmark of the eight shapes, session 7; mpc/README.md), and allocation-free for fixed sizes (tested).
// Ĥ's Cholesky factor and L⁻¹ come from a fixed-size column-AXPY routine instead of Eigen's LLT.
//
// RT class: the constructor allocates (N stages); Factorize and Solve are noexcept and allocation-free.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cstdint>
#include <vector>

#include "locomanip/mpc/types.hpp"

namespace locomanip::mpc {

inline constexpr int kNh = kNumHolonomicRows;  // stage equality rows handled by the null-space projection
inline constexpr int kNw = kNu - kNh;          // reduced input dimension

using StateMatrix = Eigen::Matrix<double, kNx, kNx>;
using InputStateMatrix = Eigen::Matrix<double, kNu, kNx>;
using StateInputMatrix = Eigen::Matrix<double, kNx, kNu>;
using InputMatrix = Eigen::Matrix<double, kNu, kNu>;
using EqStateMatrix = Eigen::Matrix<double, kNh, kNx>;
using EqInputMatrix = Eigen::Matrix<double, kNh, kNu>;
using EqVector = Eigen::Matrix<double, kNh, 1>;

// The data of one stage k < N (filled by the caller before Factorize / Solve).
struct RiccatiStage {
  StateMatrix Q = StateMatrix::Zero();
  InputStateMatrix S = InputStateMatrix::Zero();
  InputMatrix R = InputMatrix::Zero();
  StateVector q = StateVector::Zero();
  InputVector r = InputVector::Zero();
  StateMatrix A = StateMatrix::Zero();
  StateInputMatrix B = StateInputMatrix::Zero();
  StateVector b = StateVector::Zero();
  EqStateMatrix C = EqStateMatrix::Zero();
  EqInputMatrix D = EqInputMatrix::Zero();
  EqVector e = EqVector::Zero();
};

struct RiccatiTerminal {
  StateMatrix Q = StateMatrix::Zero();
  StateVector q = StateVector::Zero();
};

class RiccatiRecursion {
 public:
  enum class Result : uint8_t { kOk, kNotPositiveDefinite, kRankDeficient };

  explicit RiccatiRecursion(int N);

  int horizon() const noexcept { return N_; }
  RiccatiStage& stage(int k) noexcept { return stages_[k]; }
  const RiccatiStage& stage(int k) const noexcept { return stages_[k]; }
  RiccatiTerminal& terminal() noexcept { return terminal_; }
  const RiccatiTerminal& terminal() const noexcept { return terminal_; }

  // Optional: the structural nonzeros of A (off the diagonal) and of B, the same at every stage (a structural
  // superset: an entry outside it must be exactly zero in every stage the recursion is given). Factorize then
  // scans only A's diagonal at run time instead of every entry of A and B (≈ 4 % of an NMPC solve).
  using StateMask = Eigen::Matrix<uint8_t, kNx, kNx>;
  using StateInputMask = Eigen::Matrix<uint8_t, kNx, kNu>;
  void SetStructure(const StateMask& A_offdiagonal, const StateInputMask& B) noexcept;

  // Backward matrix pass. On failure failed_stage() names the stage. first_state_fixed: see above.
  Result Factorize(bool first_state_fixed = false) noexcept;
  int failed_stage() const noexcept { return failed_stage_; }
  // Backward vector pass + forward pass (after a successful Factorize).
  void Solve(const StateVector& dx0) noexcept;

  const StateVector& dx(int k) const noexcept { return dx_[k]; }  // k = 0..N
  const InputVector& du(int k) const noexcept { return du_[k]; }  // k < N
  const StateVector& pi(int k) const noexcept { return pi_[k]; }  // k < N: dynamics multipliers
  const EqVector& eta(int k) const noexcept { return eta_[k]; }   // k < N: stage equality multipliers
  // Cost-to-go of the last factorisation/solve (for tests; P(0) is not computed with first_state_fixed).
  const StateMatrix& P(int k) const noexcept { return work_[k].P; }
  // Number of stages of the last Factorize that used the Householder basis (b) instead of the pivot block
  // (a).
  int householder_stages() const noexcept { return householder_stages_; }

 private:
  using PivotLu = Eigen::PartialPivLU<Eigen::Matrix<double, kNh, kNh>>;
  struct Work {
    StateMatrix P;         // P_k
    StateVector p;         // p_k
    InputStateMatrix Qux;  // Q̄ux
    InputMatrix Quu;       // Q̄uu
    InputVector qu;        // q̄u
    InputStateMatrix K;    // K
    InputVector k;         // k
    bool pivot = true;     // case (a) of the header comment
    // (a): LU of D_λ, M = −D_λ⁻¹ D_w, and L⁻¹ (with its transpose) for Ĥ = L Lᵀ. The explicit triangular
    // inverse turns the 16×16 triangular solves (Eigen's generic blocked kernel at this size) into fixed-size
    // vectorised products; a triangular inverse is accurate componentwise (Higham, "Accuracy and Stability of
    // Numerical Algorithms", 2nd ed., §8.3), unlike the explicit Ĥ⁻¹ (tried: 4× the dense-KKT deviation).
    PivotLu lu;
    Eigen::Matrix<double, kNh, kNw> M;
    Eigen::Matrix<double, kNw, kNw> Linv, LinvT;
    Eigen::Matrix<double, kNh, kNx> Tl;  // T_λ = −D_λ⁻¹ C (Solve's p uses Kᵀh = T_λᵀ h_λ)
    // (b): Householder basis.
    Eigen::Matrix<double, kNu, kNh> Y;
    Eigen::Matrix<double, kNu, kNw> Z;
    Eigen::Matrix<double, kNh, kNh> RD;  // upper triangular R_D
    Eigen::LLT<Eigen::Matrix<double, kNw, kNw>> llt;
  };
  // Nonzero lists of A − 1 and B (union over the stages) into e_*, b_*, ne_, nb_.
  void Pattern() noexcept;
  // Stage k's Q̄xx (unless skip_x), Q̄ux, Q̄uu from P_{k+1}, over the nonzeros of A − 1 and B.
  void StageQuadratic(int k, bool skip_x, StateMatrix& Qxx) noexcept;
  // Null-space basis of stage k's D: fills w.pivot and (a) w.lu, w.M or (b) w.Y, w.Z, w.RD; T into T.
  Result Basis(int k, InputStateMatrix& T) noexcept;
  int N_;
  int failed_stage_ = -1;
  int householder_stages_ = 0;
  bool first_state_fixed_ = false;
  std::vector<RiccatiStage> stages_;
  RiccatiTerminal terminal_;
  std::vector<Work> work_;  // N + 1 (work_[N].P, p: terminal)
  std::vector<StateVector> dx_, pi_;
  std::vector<InputVector> du_;
  std::vector<EqVector> eta_;
  // Scratch. The nonzeros of A − 1 and B are kept column by column (compressed sparse columns: row index and
  // value lists, column c's entries at [ptr[c], ptr[c+1]) ).
  StateMatrix PA_, T1_, X_;
  StateInputMatrix PB_;
  InputStateMatrix PBt_, BtPE_;
  std::array<uint8_t, kNx * kNx> e_i_{};
  std::array<double, kNx * kNx> e_v_{};
  std::array<uint16_t, kNx + 1> e_ptr_{};
  std::array<uint8_t, kNx * kNu> b_i_{};
  std::array<double, kNx * kNu> b_v_{};
  std::array<uint16_t, kNu + 1> b_ptr_{};
  int ne_ = 0, nb_ = 0;
  // SetStructure: the off-diagonal pattern of A by columns (rows in e_off_i_, column c at
  // [e_off_ptr_[c], e_off_ptr_[c+1])); B's lists above are then fixed.
  bool have_structure_ = false;
  std::array<uint8_t, kNx * kNx> e_off_i_{};
  std::array<uint16_t, kNx + 1> e_off_ptr_{};
};

}  // namespace locomanip::mpc
