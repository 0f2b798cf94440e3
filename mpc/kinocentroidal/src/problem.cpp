#include "locomanip/mpc/kinocentroidal/problem.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace locomanip::mpc::kinocentroidal {

namespace {

Dims MakeDims(int N) {
  Dims d;
  d.N = N;
  d.nx = kNx;
  d.nu = kNu;
  d.n_dyn = kNumDynamicsRows;
  d.n_hol = 0;
  d.n_fric = kNumFrictionRows;
  return d;
}

}  // namespace

KinoProblem::KinoProblem(const KinoModel& model, const KinoConfig& config)
    : dims_(MakeDims(config.horizon)),
      config_(config),
      model_(model),
      scale_(config.weights.cost_scale),
      stages_(static_cast<std::size_t>(config.horizon)),
      x_ref_(static_cast<std::size_t>(config.horizon + 1), State::Zero()),
      u_ref_(static_cast<std::size_t>(config.horizon + 1), Input::Zero()) {
  const KinoWeights& w = config.weights;
  // Angular momentum per unit mass k̄ ≈ (I_G/M) ω: Q_ω on ω becomes Q_ω (M/I_G,ii)² on k̄, with the locked
  // inertia at the nominal arm pose (x and y share their mean so that the weight does not depend on the yaw).
  const Mat3 I_bar = model.Kinematics(Vec4(0.0, 3.8, 5.6, 0.0)).I_bar;
  const double ixy = 0.5 * (I_bar(0, 0) + I_bar(1, 1));
  const Vec3 Q_k(w.Q_omega.x() / (ixy * ixy), w.Q_omega.y() / (ixy * ixy),
                 w.Q_omega.z() / (I_bar(2, 2) * I_bar(2, 2)));
  W_stage_ << w.Q_v, Q_k, w.Q_p, w.Q_theta, w.Q_q;
  W_terminal_ = W_stage_;
  W_terminal_.head<12>() *= w.base_terminal_factor;
  W_terminal_.tail<4>() *= w.arm_terminal_factor;
  W_input_.head<12>().setConstant(w.R_grf);
  W_input_.tail<4>() = w.R_qd;

  // Sparsity: union of the nonzeros of the dense stage blocks at seeded random points, every foot in stance.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Matrix<bool, kNumStageRows, kNz> jac_nz = Eigen::Matrix<bool, kNumStageRows, kNz>::Constant(false);
  Eigen::Matrix<bool, kNz, kNz> hess_nz = Eigen::Matrix<bool, kNz, kNz>::Constant(false);
  for (int trial = 0; trial < 4; ++trial) {
    StageVector s;
    for (int i = 0; i < kNz; ++i) s(i) = uni(rng);
    s.segment<4>(xi::kQ) += Vec4(0.0, 3.8, 5.6, 0.0);
    FootPositions feet;
    for (auto& f : feet) f = Vec3(uni(rng), uni(rng), uni(rng));
    StageRows lambda;
    for (int i = 0; i < kNumStageRows; ++i) lambda(i) = uni(rng);
    model.StageJacobianAt(s, feet, config.sampling_time, config.friction_coefficient, J_);
    model.StageHessianAt(s, config.sampling_time, lambda, H_);
    jac_nz = jac_nz.array() || (J_.array() != 0.0);
    hess_nz = hess_nz.array() || (H_.array() != 0.0);
  }
  for (int i = 0; i < kNz; ++i) hess_nz(i, i) = true;  // the cost
  for (int r = 0; r < kNumStageRows; ++r) {
    for (int c = 0; c < kNz; ++c)
      if (jac_nz(r, c)) jac_local_.emplace_back(r, c);
    if (r < kNx) jac_local_.emplace_back(r, kNz + r);  // ∂/∂x_{k+1} = 1
  }
  for (int i = 0; i < kNz; ++i)
    for (int j = 0; j <= i; ++j)
      if (hess_nz(i, j) || hess_nz(j, i)) hess_local_.emplace_back(i, j);
  const int N = dims_.N;
  for (int k = 0; k < N; ++k) {
    for (const auto& [r, c] : jac_local_) {
      jac_rows_.push_back(dims_.row_offset(k) + r);
      jac_cols_.push_back(dims_.x_offset(k) + c);
    }
    for (const auto& [i, j] : hess_local_) {
      hess_rows_.push_back(dims_.x_offset(k) + i);
      hess_cols_.push_back(dims_.x_offset(k) + j);
    }
  }
  for (int i = 0; i < kNx; ++i) {
    hess_rows_.push_back(dims_.x_offset(N) + i);
    hess_cols_.push_back(dims_.x_offset(N) + i);
  }
}

StageVector KinoProblem::StageAt(const double* z, int k) const noexcept {
  return Eigen::Map<const StageVector>(z + dims_.x_offset(k));
}

double KinoProblem::EvalObjective(const double* z) const noexcept {
  double f = 0.0;
  const int N = dims_.N;
  for (int k = 0; k < N; ++k) {
    const StageVector s = StageAt(z, k);
    f += (W_stage_.array() * (s.head<kNx>() - x_ref_[k]).array().square()).sum();
    f += (W_input_.array() * (s.tail<kNu>() - u_ref_[k]).array().square()).sum();
  }
  const State xN = Eigen::Map<const State>(z + dims_.x_offset(N));
  f += (W_terminal_.array() * (xN - x_ref_[N]).array().square()).sum();
  return scale_ * f;
}

void KinoProblem::EvalObjectiveGradient(const double* z, double* grad) const noexcept {
  const int N = dims_.N;
  for (int k = 0; k < N; ++k) {
    const StageVector s = StageAt(z, k);
    Eigen::Map<StageVector> g(grad + dims_.x_offset(k));
    g.head<kNx>() = 2.0 * scale_ * (W_stage_.array() * (s.head<kNx>() - x_ref_[k]).array()).matrix();
    g.tail<kNu>() = 2.0 * scale_ * (W_input_.array() * (s.tail<kNu>() - u_ref_[k]).array()).matrix();
  }
  const State xN = Eigen::Map<const State>(z + dims_.x_offset(N));
  Eigen::Map<State>(grad + dims_.x_offset(N)) =
      2.0 * scale_ * (W_terminal_.array() * (xN - x_ref_[N]).array()).matrix();
}

void KinoProblem::EvalConstraints(const double* z, double* c) const noexcept {
  StageRows rows;
  for (int k = 0; k < dims_.N; ++k) {
    const State x_next = Eigen::Map<const State>(z + dims_.x_offset(k + 1));
    model_.StageRowsAt(StageAt(z, k), x_next, stages_[k].feet, config_.sampling_time,
                       config_.friction_coefficient, rows);
    Eigen::Map<StageRows>(c + dims_.row_offset(k)) = rows;
  }
}

void KinoProblem::JacobianStructure(int* rows, int* cols) const noexcept {
  std::copy(jac_rows_.begin(), jac_rows_.end(), rows);
  std::copy(jac_cols_.begin(), jac_cols_.end(), cols);
}

void KinoProblem::EvalJacobian(const double* z, double* values) const noexcept {
  std::size_t n = 0;
  for (int k = 0; k < dims_.N; ++k) {
    model_.StageJacobianAt(StageAt(z, k), stages_[k].feet, config_.sampling_time,
                           config_.friction_coefficient, J_);
    for (const auto& [r, c] : jac_local_) values[n++] = c < kNz ? J_(r, c) : 1.0;
  }
}

void KinoProblem::HessianStructure(int* rows, int* cols) const noexcept {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
}

void KinoProblem::EvalHessian(const double* z, double obj_factor, const double* lambda,
                              double* values) const noexcept {
  std::size_t n = 0;
  const int N = dims_.N;
  StageVector w;
  for (int k = 0; k < N; ++k) {
    const StageRows lk = Eigen::Map<const StageRows>(lambda + dims_.row_offset(k));
    model_.StageHessianAt(StageAt(z, k), config_.sampling_time, lk, H_);
    w << W_stage_, W_input_;
    H_.diagonal() += 2.0 * scale_ * obj_factor * w;
    for (const auto& [i, j] : hess_local_) values[n++] = H_(i, j);
  }
  for (int i = 0; i < kNx; ++i) values[n++] = 2.0 * scale_ * obj_factor * W_terminal_(i);
}

void KinoProblem::VariableBounds(double* lo, double* up) const noexcept {
  const int nz = dims_.num_variables();
  std::fill(lo, lo + nz, -kInfinity);
  std::fill(up, up + nz, kInfinity);
  for (int i = 0; i < kNx; ++i) lo[i] = up[i] = x0_(i);  // x_0 = x̂
  const Vec4& qd_max = model_.velocity_limit();
  for (int k = 0; k < dims_.N; ++k) {
    const int u = dims_.u_offset(k);
    for (int l = 0; l < kNumFeet; ++l) {
      const int f = u + ui::kF + 3 * l;
      if (stages_[k].contact[l]) {
        lo[f + 2] = config_.min_normal_force;
        up[f + 2] = config_.max_normal_force;
      } else {
        for (int a = 0; a < 3; ++a) lo[f + a] = up[f + a] = 0.0;  // swing: E u = 0
      }
    }
    for (int j = 0; j < 4; ++j) {
      lo[u + ui::kQd + j] = -qd_max(j);
      up[u + ui::kQd + j] = qd_max(j);
    }
  }
}

void KinoProblem::ConstraintBounds(double* lo, double* up) const noexcept {
  for (int k = 0; k < dims_.N; ++k) {
    const int r = dims_.row_offset(k);
    for (int i = 0; i < kNx; ++i) lo[r + i] = up[r + i] = 0.0;
    for (int l = 0; l < kNumFeet; ++l)
      for (int a = 0; a < 4; ++a) {
        lo[r + kNx + 4 * l + a] = -kInfinity;
        up[r + kNx + 4 * l + a] = stages_[k].contact[l] ? 0.0 : kInfinity;
      }
  }
}

KinoProblem::Residuals KinoProblem::EvalResiduals(const double* z) const noexcept {
  Residuals r;
  StageRows rows;
  for (int k = 0; k < dims_.N; ++k) {
    const State x_next = Eigen::Map<const State>(z + dims_.x_offset(k + 1));
    model_.StageRowsAt(StageAt(z, k), x_next, stages_[k].feet, config_.sampling_time,
                       config_.friction_coefficient, rows);
    r.dynamics = std::max(r.dynamics, rows.head<kNx>().cwiseAbs().maxCoeff());
    for (int l = 0; l < kNumFeet; ++l)
      if (stages_[k].contact[l]) r.friction = std::max(r.friction, rows.segment<4>(kNx + 4 * l).maxCoeff());
  }
  // Simple bounds (the static parts of VariableBounds, recomputed here without a buffer).
  for (int i = 0; i < kNx; ++i) r.bounds = std::max(r.bounds, std::abs(z[i] - x0_(i)));
  const Vec4& qd_max = model_.velocity_limit();
  for (int k = 0; k < dims_.N; ++k) {
    const int u = dims_.u_offset(k);
    for (int l = 0; l < kNumFeet; ++l) {
      const double* f = z + u + ui::kF + 3 * l;
      if (stages_[k].contact[l]) {
        r.bounds = std::max({r.bounds, config_.min_normal_force - f[2], f[2] - config_.max_normal_force});
      } else {
        r.bounds = std::max({r.bounds, std::abs(f[0]), std::abs(f[1]), std::abs(f[2])});
      }
    }
    for (int j = 0; j < 4; ++j) r.bounds = std::max(r.bounds, std::abs(z[u + ui::kQd + j]) - qd_max(j));
  }
  r.friction = std::max(r.friction, 0.0);
  r.bounds = std::max(r.bounds, 0.0);
  return r;
}

void KinoProblem::ColdStartGuess(double* z) const noexcept {
  const int N = dims_.N;
  for (int k = 0; k <= N; ++k) Eigen::Map<State>(z + dims_.x_offset(k)) = x0_;
  const double weight = -model_.mass() * model_.gravity().z();
  for (int k = 0; k < N; ++k) {
    Eigen::Map<Input> u(z + dims_.u_offset(k));
    u.setZero();
    int n = 0;
    for (int l = 0; l < kNumFeet; ++l) n += stages_[k].contact[l] ? 1 : 0;
    for (int l = 0; l < kNumFeet; ++l) {
      if (!stages_[k].contact[l] || n == 0) continue;
      u(ui::kF + 3 * l + 2) = std::clamp(weight / n, config_.min_normal_force, config_.max_normal_force);
    }
  }
}

}  // namespace locomanip::mpc::kinocentroidal
