#include "locomanip/mpc/stage.hpp"

#include "generated/srb_core_generated.hpp"
#include "locomanip/model/spatial.hpp"

#include <array>

namespace locomanip::mpc {

namespace {

using Core = Eigen::Matrix<double, 12, 1>;
using CoreJacobian = Eigen::Matrix<double, 12, 12>;
// First-order forward mode over the 12 core inputs.
using AD12 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 12, 1>>;
// Forward over forward: outer partials over (θ, ω) only, inner over all 12 core inputs. The core is affine in
// (τ_c, f_int), so the (τ_c, f_int) × (τ_c, f_int) block of its Hessian is zero and the 6 outer partials give the
// whole Hessian.
using AD2 = Eigen::AutoDiffScalar<Eigen::Matrix<AD12, 6, 1>>;

inline Mat3 Skew(const Vec3& a) noexcept { return model::Skew<double>(a); }

// A symmetric 3 × 3 matrix as the generated code takes it: (xx, xy, xz, yy, yz, zz).
inline std::array<double, 6> SymmetricEntries(const Mat3& m) noexcept {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 1), m(1, 2), m(2, 2)};
}

}  // namespace

void SrbCoreLagrangianDerivativesAutodiff(const CoreVector& w, const SrbConstants& c, const CoreVector& mu,
                                          CoreVector& g, CoreMatrix& H) noexcept {
  Eigen::Matrix<AD2, 12, 1> w_ad;
  for (int i = 0; i < 12; ++i) {
    w_ad(i).value() = AD12(w(i), 12, i);
    for (int j = 0; j < 6; ++j) {
      w_ad(i).derivatives()(j) = AD12(i == j ? 1.0 : 0.0, Eigen::Matrix<double, 12, 1>::Zero());
    }
  }
  const Eigen::Matrix<AD2, 12, 1> o_ad = SrbCore<AD2>(w_ad, c);
  AD2 L = o_ad(0) * mu(0);
  for (int r = 1; r < 12; ++r) L += o_ad(r) * mu(r);
  g = L.value().derivatives();
  H.setZero();
  for (int i = 0; i < 6; ++i) H.row(i) = L.derivatives()(i).derivatives().transpose();
  H.block<6, 6>(6, 0) = H.block<6, 6>(0, 6).transpose();
}

void SrbCoreLagrangianDerivatives(const CoreVector& w, const SrbConstants& c, const CoreVector& mu, CoreVector& g,
                                  CoreMatrix& H) noexcept {
  const std::array<double, 6> Iv = SymmetricEntries(c.inertia_B), Jv = SymmetricEntries(c.inertia_B_inv);
  double rows[72];
  generated::SrbCoreLagrangianDerivatives(w.data(), mu.data(), Iv.data(), Jv.data(), c.d_B.data(), c.alpha, c.beta,
                                          g.data(), rows);
  H.setZero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 12; ++j) H(i, j) = rows[12 * i + j];
  H.block<6, 6>(6, 0) = H.block<6, 6>(0, 6).transpose();
}

void SrbCoreJacobianAutodiff(const CoreVector& w, const SrbConstants& c, CoreVector& o,
                             CoreMatrix& J) noexcept {
  Eigen::Matrix<AD12, 12, 1> w_ad;
  for (int i = 0; i < 12; ++i) w_ad(i) = AD12(w(i), 12, i);
  const Eigen::Matrix<AD12, 12, 1> o_ad = SrbCore<AD12>(w_ad, c);
  for (int r = 0; r < 12; ++r) {
    o(r) = o_ad(r).value();
    J.row(r) = o_ad(r).derivatives().transpose();
  }
}

void SrbCoreJacobian(const CoreVector& w, const SrbConstants& c, CoreVector& o, CoreMatrix& J) noexcept {
  const std::array<double, 6> Iv = SymmetricEntries(c.inertia_B), Jv = SymmetricEntries(c.inertia_B_inv);
  Eigen::Matrix<double, 12, 12, Eigen::RowMajor> rows;
  generated::SrbCoreJacobian(w.data(), Iv.data(), Jv.data(), c.d_B.data(), c.alpha, c.beta, o.data(), rows.data());
  J = rows;
}

namespace {

// E_W(θ_b)ᵀ τ and its derivative with respect to θ_b.
void EwTransposeTimes(const Vec3& th, const Vec3& tau, Vec3& out, Mat3& d_dtheta) noexcept {
  const double sp = std::sin(th(1)), cp = std::cos(th(1)), sy = std::sin(th(2)), cy = std::cos(th(2));
  out << cy * cp * tau(0) + sy * cp * tau(1) - sp * tau(2), -sy * tau(0) + cy * tau(1), tau(2);
  d_dtheta.setZero();
  d_dtheta(0, 1) = -cy * sp * tau(0) - sy * sp * tau(1) - cp * tau(2);
  d_dtheta(0, 2) = -sy * cp * tau(0) + cy * cp * tau(1);
  d_dtheta(1, 2) = -cy * tau(0) - sy * tau(1);
}

}  // namespace

HolonomicResidual EvaluateHolonomic(const StateVector& x, const SrbConstants& c) noexcept {
  HolonomicResidual r;
  const Vec3 theta = x.segment<3>(xi::kTheta), omega = x.segment<3>(xi::kOmega);
  const Vec3 Rd = model::RotationZYX<double>(theta) * c.d_B;
  r.phi.head<3>() = x.segment<3>(xi::kP) + Rd - x.segment<3>(xi::kPb);
  r.phi.tail<3>() = theta - x.segment<3>(xi::kThetaB);
  r.phi_dot.head<3>() = x.segment<3>(xi::kV) + omega.cross(Rd) - x.segment<3>(xi::kPbDot);
  r.phi_dot.tail<3>() = EulerRatesFromWorldOmega<double>(theta, omega) - x.segment<3>(xi::kThetaBDot);
  return r;
}

StageModel::StageModel(const SrbConstants& constants, const model::Model<double, 4>& arm_model)
    : c_(constants), gravity_(arm_model) {}

void StageModel::CoreInput(const StateVector& x, const InputVector& u, const FootPositions& feet,
                           Core& w) const noexcept {
  const Vec3 p = x.segment<3>(xi::kP);
  Vec3 tau_c = u.segment<3>(ui::kTauInt);
  for (int l = 0; l < kNumFeet; ++l) tau_c += (feet[l] - p).cross(u.segment<3>(3 * l));
  w << x.segment<3>(xi::kTheta), x.segment<3>(xi::kOmega), tau_c, u.segment<3>(ui::kFint);
}

void StageModel::EvalConstraints(const StateVector& x, const InputVector& u, const StateVector& xn,
                                 const StageContext& ctx, StageRows& c) noexcept {
  Core w;
  CoreInput(x, u, *ctx.feet, w);
  const Core o = SrbCore<double>(w, c_);
  const ArmVector q = x.segment<10>(xi::kArm);
  ArmVector G;
  ArmMatrix dG;
  gravity_.Compute(q, G, dG);
  ArmVector JtL = ArmVector::Zero();
  JtL.head<3>() = u.segment<3>(ui::kFint);
  Mat3 unused;
  Vec3 ew;
  EwTransposeTimes(q.segment<3>(3), u.segment<3>(ui::kTauInt), ew, unused);
  JtL.segment<3>(3) = ew;
  ArmVector Bu = ArmVector::Zero();
  Bu.tail<4>() = u.segment<4>(ui::kTau);
  const ArmVector qdd = (*ctx.D_inv) * (Bu - G - JtL);
  Vec3 F = u.segment<3>(ui::kFint);
  for (int l = 0; l < kNumFeet; ++l) F += u.segment<3>(3 * l);
  const Vec3 pdd = F / c_.mass + c_.gravity;
  const double Ts = c_.Ts, a2 = 2.0 * c_.alpha, b2 = c_.beta * c_.beta;

  c.segment<3>(0) = xn.segment<3>(xi::kP) - x.segment<3>(xi::kP) - Ts * x.segment<3>(xi::kV);
  c.segment<3>(3) = xn.segment<3>(xi::kV) - x.segment<3>(xi::kV) - Ts * pdd;
  c.segment<3>(6) = xn.segment<3>(xi::kTheta) - x.segment<3>(xi::kTheta) - Ts * o.segment<3>(0);
  c.segment<3>(9) = xn.segment<3>(xi::kOmega) - x.segment<3>(xi::kOmega) - Ts * o.segment<3>(3);
  c.segment<10>(12) = xn.segment<10>(xi::kArm) - q - Ts * x.segment<10>(xi::kArmVel);
  c.segment<10>(22) = xn.segment<10>(xi::kArmVel) - x.segment<10>(xi::kArmVel) - Ts * qdd;
  c.segment<3>(32) = pdd + o.segment<3>(6) - qdd.head<3>() +
                     a2 * (x.segment<3>(xi::kV) - x.segment<3>(xi::kPbDot)) +
                     b2 * (x.segment<3>(xi::kP) - x.segment<3>(xi::kPb));
  c.segment<3>(35) = o.segment<3>(9) - qdd.segment<3>(3) - a2 * x.segment<3>(xi::kThetaBDot) +
                     b2 * (x.segment<3>(xi::kTheta) - x.segment<3>(xi::kThetaB));
  for (int l = 0; l < kNumFeet; ++l) {
    const double fx = u(3 * l), fy = u(3 * l + 1), mfz = ctx.mu * u(3 * l + 2);
    c.segment<4>(38 + 4 * l) << fx - mfz, -fx - mfz, fy - mfz, -fy - mfz;
  }
}

void StageModel::EvalJacobian(const StateVector& x, const InputVector& u, const StageContext& ctx,
                              StageJacobian& J) noexcept {
  constexpr int U = kNx;  // column offset of u in (x, u)
  const FootPositions& feet = *ctx.feet;
  const ArmMatrix& Di = *ctx.D_inv;
  Core w, o;
  CoreInput(x, u, feet, w);
  CoreJacobian Jo;
  SrbCoreJacobian(w, c_, o, Jo);
  // Do = ∂o/∂(x, u) = Jo · ∂w/∂(x, u).
  Eigen::Matrix<double, 12, kNz>& Do = Do_;
  const Vec3 p = x.segment<3>(xi::kP);
  Do.middleCols<3>(xi::kTheta) = Jo.middleCols<3>(0);
  Do.middleCols<3>(xi::kOmega) = Jo.middleCols<3>(3);
  Mat3 Sf = Mat3::Zero();
  for (int l = 0; l < kNumFeet; ++l) {
    Sf += Skew(u.segment<3>(3 * l));
    Do.middleCols<3>(U + 3 * l) = Jo.middleCols<3>(6) * Skew(feet[l] - p);
  }
  Do.middleCols<3>(xi::kP) = Jo.middleCols<3>(6) * Sf;
  Do.middleCols<3>(U + ui::kTauInt) = Jo.middleCols<3>(6);
  Do.middleCols<3>(U + ui::kFint) = Jo.middleCols<3>(9);

  // ∂q̈/∂(x, u) with q̈ = D̄⁻¹ (B u_arm − G(q) − Jᵀλ).
  const ArmVector q = x.segment<10>(xi::kArm);
  ArmVector G;
  ArmMatrix dG;
  gravity_.Compute(q, G, dG);
  Vec3 ew;
  Mat3 dew;
  EwTransposeTimes(q.segment<3>(3), u.segment<3>(ui::kTauInt), ew, dew);
  dG.block<3, 3>(3, 3) += dew;  // ∂(G + Jᵀλ)/∂q
  Eigen::Matrix<double, 10, kNz>& Dq = Dq_;
  Dq.middleCols<10>(xi::kArm) = -Di * dG;
  Dq.middleCols<4>(U + ui::kTau) = Di.middleCols<4>(6);
  Dq.middleCols<3>(U + ui::kFint) = -Di.middleCols<3>(0);
  Mat3 EwT;
  {
    const Mat3 Ew = model::EulerRatesToWorldAngularVelocity<double>(q.segment<3>(3));
    EwT = Ew.transpose();
  }
  Dq.middleCols<3>(U + ui::kTauInt) = -Di.middleCols<3>(3) * EwT;

  const double Ts = c_.Ts, a2 = 2.0 * c_.alpha, b2 = c_.beta * c_.beta, im = 1.0 / c_.mass;
  const Mat3 I3 = Mat3::Identity();
  // Rows 6–11 and 22–37 are assigned whole below; only the sparse rows are cleared (32 of 54: the full clear
  // was the largest single cost of the stage Jacobian, measured with perf).
  J.topRows<6>().setZero();
  J.middleRows<10>(12).setZero();
  J.bottomRows<kNumFrictionRows>().setZero();
  // p rows
  J.block<3, 3>(0, xi::kP) = -I3;
  J.block<3, 3>(0, xi::kV) = -Ts * I3;
  // v rows
  J.block<3, 3>(3, xi::kV) = -I3;
  for (int l = 0; l < kNumFeet; ++l) J.block<3, 3>(3, U + 3 * l) = -Ts * im * I3;
  J.block<3, 3>(3, U + ui::kFint) = -Ts * im * I3;
  // θ, ω rows
  J.block<6, kNz>(6, 0) = -Ts * Do.topRows<6>();
  J.block<3, 3>(6, xi::kTheta) -= I3;
  J.block<3, 3>(9, xi::kOmega) -= I3;
  // q, q̇ rows
  J.block<10, 10>(12, xi::kArm) = -ArmMatrix::Identity();
  J.block<10, 10>(12, xi::kArmVel) = -Ts * ArmMatrix::Identity();
  J.block<10, kNz>(22, 0) = -Ts * Dq;
  J.block<10, 10>(22, xi::kArmVel) -= ArmMatrix::Identity();
  // holonomic position rows
  J.block<3, kNz>(32, 0) = Do.middleRows<3>(6) - Dq.topRows<3>();
  for (int l = 0; l < kNumFeet; ++l) J.block<3, 3>(32, U + 3 * l) += im * I3;
  J.block<3, 3>(32, U + ui::kFint) += im * I3;
  J.block<3, 3>(32, xi::kV) += a2 * I3;
  J.block<3, 3>(32, xi::kPbDot) -= a2 * I3;
  J.block<3, 3>(32, xi::kP) += b2 * I3;
  J.block<3, 3>(32, xi::kPb) -= b2 * I3;
  // holonomic orientation rows
  J.block<3, kNz>(35, 0) = Do.middleRows<3>(9) - Dq.middleRows<3>(3);
  J.block<3, 3>(35, xi::kThetaBDot) -= a2 * I3;
  J.block<3, 3>(35, xi::kTheta) += b2 * I3;
  J.block<3, 3>(35, xi::kThetaB) -= b2 * I3;
  // friction pyramid
  for (int l = 0; l < kNumFeet; ++l) {
    const int r = 38 + 4 * l, cf = U + 3 * l;
    J(r + 0, cf) = 1.0;
    J(r + 1, cf) = -1.0;
    J(r + 2, cf + 1) = 1.0;
    J(r + 3, cf + 1) = -1.0;
    for (int i = 0; i < 4; ++i) J(r + i, cf + 2) = -ctx.mu;
  }
}

void StageModel::EvalHessian(const StateVector& x, const InputVector& u, const StageContext& ctx,
                             const StageRows& nu, StageHessian& H) noexcept {
  constexpr int U = kNx;
  const FootPositions& feet = *ctx.feet;
  const ArmMatrix& Di = *ctx.D_inv;
  const double Ts = c_.Ts;
  H.setZero();

  // SRB core: L_core = μ_oᵀ o(w), μ_o = (−Ts ν_θ, −Ts ν_ω, ν_hol,p, ν_hol,θ).
  Core w, mu_o, g;
  CoreInput(x, u, feet, w);
  mu_o << -Ts * nu.segment<3>(6), -Ts * nu.segment<3>(9), nu.segment<3>(32), nu.segment<3>(35);
  CoreJacobian Hc;
  SrbCoreLagrangianDerivatives(w, c_, mu_o, g, Hc);
  // Chain through w = (θ, ω, τ_c, f_int): H += Wᵀ Hc W with W = ∂w/∂(x, u). The core is affine in r = (τ_c,
  // f_int), so Hc = [H_aa H_ar; H_arᵀ 0] with a = (θ, ω) (contiguous in x). θ, ω, f_int are coordinates
  // themselves; τ_c = Σ_ℓ (r_ℓ − p) × f_ℓ + τ_int is linear in f_ℓ and τ_int, and p enters through
  // ∂τ_c/∂p = Σ_ℓ Skew(f_ℓ) (its curvature in (p, f_ℓ) is added below). Written out by blocks: ≈ 1 k
  // multiply-adds, where the dense 27-column product went through Eigen's general matrix kernel.
  static_assert(xi::kOmega == xi::kTheta + 3);
  constexpr int kA = xi::kTheta;  // (θ, ω) rows and columns
  H.block<6, 6>(kA, kA) += Hc.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 3> H_a_tau = Hc.block<6, 3>(0, 6), H_a_fint = Hc.block<6, 3>(0, 9);
  H.block<6, 3>(kA, U + ui::kFint) += H_a_fint;
  H.block<3, 6>(U + ui::kFint, kA) += H_a_fint.transpose();
  const auto add_tau_column = [&](int col, const Mat3& dtau_dcol) {  // one 3-column block of ∂τ_c/∂(x, u)
    Eigen::Matrix<double, 6, 3> h;
    h.noalias() = H_a_tau * dtau_dcol;
    H.block<6, 3>(kA, col) += h;
    H.block<3, 6>(col, kA) += h.transpose();
  };
  const Vec3 p = x.segment<3>(xi::kP);
  Mat3 Sf = Mat3::Zero();
  for (int l = 0; l < kNumFeet; ++l) {
    Sf += Skew(u.segment<3>(3 * l));
    add_tau_column(U + 3 * l, Skew(feet[l] - p));
  }
  add_tau_column(xi::kP, Sf);
  H.block<6, 3>(kA, U + ui::kTauInt) += H_a_tau;
  H.block<3, 6>(U + ui::kTauInt, kA) += H_a_tau.transpose();
  // + (∂L/∂τ_c) · ∇²τ_c: τ_c = Σ (r_ℓ − p) × f_ℓ is bilinear, ∂²(gᵀτ_c)/∂p∂f_ℓ = −Skew(g) (rows f_ℓ, columns p).
  const Mat3 Sg = Skew(g.segment<3>(6));
  for (int l = 0; l < kNumFeet; ++l) {
    H.block<3, 3>(U + 3 * l, xi::kP) -= Sg;
    H.block<3, 3>(xi::kP, U + 3 * l) += Sg;
  }

  // Arm: q̈ enters with the multipliers μ_q̈ = −Ts ν_q̇ − (ν_hol, 0); L_arm = ρᵀ (G(q) + J(θ_b)ᵀ λ), ρ = −D̄⁻ᵀ μ_q̈.
  ArmVector mu_qdd = -Ts * nu.segment<10>(22);
  mu_qdd.head<6>() -= nu.segment<6>(32);
  const ArmVector rho = -Di.transpose() * mu_qdd;
  const ArmVector q = x.segment<10>(xi::kArm);
  ArmVector G;
  ArmMatrix dG, HG;
  gravity_.Compute(q, rho, G, dG, HG);
  H.block<10, 10>(xi::kArm, xi::kArm) += HG;
  // ρ_θᵀ E_W(θ_b)ᵀ τ_int: second derivatives in (pitch_b, yaw_b) and the cross terms with τ_int.
  {
    const Vec3 th = q.segment<3>(3), tau = u.segment<3>(ui::kTauInt);
    const double m0 = rho(3), m1 = rho(4);
    const double sp = std::sin(th(1)), cp = std::cos(th(1)), sy = std::sin(th(2)), cy = std::cos(th(2));
    const int ip = xi::kThetaB + 1, iy = xi::kThetaB + 2, it = U + ui::kTauInt;
    const double hpp = m0 * (-cy * cp * tau(0) - sy * cp * tau(1) + sp * tau(2));
    const double hpy = m0 * (sy * sp * tau(0) - cy * sp * tau(1));
    const double hyy = m0 * (-cy * cp * tau(0) - sy * cp * tau(1)) + m1 * (sy * tau(0) - cy * tau(1));
    H(ip, ip) += hpp;
    H(ip, iy) += hpy;
    H(iy, ip) += hpy;
    H(iy, iy) += hyy;
    const Vec3 hpt = m0 * Vec3(-cy * sp, -sy * sp, -cp);
    const Vec3 hyt = m0 * Vec3(-sy * cp, cy * cp, 0.0) + m1 * Vec3(-cy, -sy, 0.0);
    H.block<1, 3>(ip, it) += hpt.transpose();
    H.block<3, 1>(it, ip) += hpt;
    H.block<1, 3>(iy, it) += hyt.transpose();
    H.block<3, 1>(it, iy) += hyt;
  }
}

void StageModel::Accelerations(const StateVector& x, const InputVector& u, const FootPositions& feet,
                               const ArmMatrix& D_inv, Vec3& p_ddot, Vec3& omega_dot, ArmVector& q_ddot) noexcept {
  Core w;
  CoreInput(x, u, feet, w);
  const Core o = SrbCore<double>(w, c_);
  Vec3 F = u.segment<3>(ui::kFint);
  for (int l = 0; l < kNumFeet; ++l) F += u.segment<3>(3 * l);
  p_ddot = F / c_.mass + c_.gravity;
  omega_dot = o.segment<3>(3);
  const ArmVector q = x.segment<10>(xi::kArm);
  ArmVector G;
  ArmMatrix dG;
  gravity_.Compute(q, G, dG);
  ArmVector rhs = -G;
  rhs.tail<4>() += u.segment<4>(ui::kTau);
  rhs.head<3>() -= u.segment<3>(ui::kFint);
  rhs.segment<3>(3) -= model::EulerRatesToWorldAngularVelocity<double>(q.segment<3>(3)).transpose() *
                       u.segment<3>(ui::kTauInt);
  q_ddot = D_inv * rhs;
}

}  // namespace locomanip::mpc
