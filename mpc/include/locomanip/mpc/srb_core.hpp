// The nonlinear core of the SRB template and of the holonomic coupling (Sambhus et al., eq. (1)–(2), (8)–(10)),
// templated on the scalar so that the same text runs on double and on Eigen::AutoDiffScalar.
//
// Everything in a stage that is nonlinear in the SRB variables depends on them only through
//   w = (θ, ω, τ_c, f_int) ∈ R^12,   τ_c = Σ_ℓ (r_ℓ − p) × f_ℓ + τ_int   (the part of τ_net that is bilinear),
// and is AFFINE in (τ_c, f_int). SrbCore computes the 12 outputs
//   o1 = θ̇ = A(θ) ω                                                       eq. (1), A = E_W(θ)⁻¹
//   o2 = ω̇ = I⁻¹ (τ_net − ω × I ω),  I = R I_B Rᵀ,  τ_net = τ_c + (R d) × f_int          eq. (1)–(2)
//   o3 = −(R d) × ω̇ + ω × (ω × R d) + 2α ω × (R d) + β² R d                 (position rows of (10), + Baumgarte)
//   o4 = A ω̇ + Ȧ ω + 2α A ω,  Ȧ ω := ∂(A(θ) ω)/∂θ · A(θ) ω                 (orientation rows of (10), + Baumgarte)
// The affine remainder of each row (p̈, p_b, q̈, ...) is added in stage.cpp.
//
// Sign convention of eq. (2): a force f applied at point r produces the torque (r − p) × f about the CoM p, so we
// use r^ℓ := p_foot,ℓ − p (CoM → foot). The paper's text calls r^ℓ "the vector from foot ℓ to the CoM", which
// with 𝕊(r^ℓ) f^ℓ would flip the sign of every GRF moment; we take the physically correct one. Likewise
// r_int = R(θ) d (CoM → interaction point Bo).
//
// RT class: noexcept, allocation-free (fixed-size types only).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "locomanip/model/floating_arm.hpp"

namespace locomanip::mpc {

// Constants of the SRB template and of the discretisation, fixed at setup.
struct SrbConstants {
  double mass = 15.0;                                  // m: SRB mass (quadruped without the arm), kg
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Identity();      // I^B about the CoM, trunk axes
  Eigen::Matrix3d inertia_B_inv = Eigen::Matrix3d::Identity();  // (I^B)⁻¹
  Eigen::Vector3d d_B = Eigen::Vector3d::Zero();       // d: CoM → arm base origin Bo, trunk axes (eq. (7))
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  // −g_0 of eq. (1): the gravitational acceleration
  double Ts = 1.0 / 60.0;                              // sampling time
  double alpha = 30.0;                                 // Baumgarte damping  (1/s): φ̈ + 2α φ̇ + β² φ = 0
  double beta = 30.0;                                  // Baumgarte stiffness (1/s)
};

// θ̇ = A(θ) ω for ZYX Euler angles and world-frame ω (inverse of model::EulerRatesToWorldAngularVelocity).
template <typename T>
Eigen::Matrix<T, 3, 1> EulerRatesFromWorldOmega(const Eigen::Matrix<T, 3, 1>& theta,
                                                const Eigen::Matrix<T, 3, 1>& omega) noexcept {
  using std::cos;
  using std::sin;
  const T sp = sin(theta(1)), cp = cos(theta(1)), sy = sin(theta(2)), cy = cos(theta(2));
  const T c = cy * omega(0) + sy * omega(1);  // = cos(pitch) · roll rate
  Eigen::Matrix<T, 3, 1> rates;
  rates << c / cp, -sy * omega(0) + cy * omega(1), omega(2) + sp * c / cp;
  return rates;
}

// Ȧ ω = ∂(A(θ) ω)/∂θ · θ̇ with ω held fixed and θ̇ = A(θ) ω (the second term of the second derivative of θ).
template <typename T>
Eigen::Matrix<T, 3, 1> EulerRateCurvature(const Eigen::Matrix<T, 3, 1>& theta, const Eigen::Matrix<T, 3, 1>& omega,
                                          const Eigen::Matrix<T, 3, 1>& theta_dot) noexcept {
  using std::cos;
  using std::sin;
  const T sp = sin(theta(1)), cp = cos(theta(1)), sy = sin(theta(2)), cy = cos(theta(2));
  const T c = cy * omega(0) + sy * omega(1);   // ∂c/∂yaw = s
  const T s = -sy * omega(0) + cy * omega(1);  // ∂s/∂yaw = −c
  const T pd = theta_dot(1), yd = theta_dot(2);
  const T icp = T(1) / cp;
  Eigen::Matrix<T, 3, 1> out;
  out << c * sp * icp * icp * pd + s * icp * yd,   //
      -c * yd,                                    //
      c * icp * icp * pd + sp * icp * s * yd;
  return out;
}

// w = (θ, ω, τ_c, f_int) → (o1, o2, o3, o4) as documented above.
template <typename T>
Eigen::Matrix<T, 12, 1> SrbCore(const Eigen::Matrix<T, 12, 1>& w, const SrbConstants& c) noexcept {
  using V3 = Eigen::Matrix<T, 3, 1>;
  using M3 = Eigen::Matrix<T, 3, 3>;
  const V3 theta = w.template segment<3>(0);
  const V3 omega = w.template segment<3>(3);
  const V3 tau_c = w.template segment<3>(6);
  const V3 f_int = w.template segment<3>(9);
  const M3 R = model::RotationZYX<T>(theta);
  const V3 Rd = R * c.d_B.template cast<T>();
  // Body-axis form of eq. (1): ω̇ = R I_B⁻¹ (Rᵀ τ − ω_B × I_B ω_B), ω_B = Rᵀ ω (equal to I⁻¹(τ − ω × I ω)).
  const V3 omega_B = R.transpose() * omega;
  const V3 tau = tau_c + Rd.cross(f_int);
  const V3 Iw = c.inertia_B.template cast<T>() * omega_B;
  const V3 omega_dot = R * (c.inertia_B_inv.template cast<T>() * (R.transpose() * tau - omega_B.cross(Iw)));
  const V3 theta_dot = EulerRatesFromWorldOmega<T>(theta, omega);
  const V3 omega_x_Rd = omega.cross(Rd);
  const T two_alpha = T(2.0 * c.alpha), beta2 = T(c.beta * c.beta);
  Eigen::Matrix<T, 12, 1> out;
  out.template segment<3>(0) = theta_dot;
  out.template segment<3>(3) = omega_dot;
  out.template segment<3>(6) = -Rd.cross(omega_dot) + omega.cross(omega_x_Rd) + two_alpha * omega_x_Rd + beta2 * Rd;
  out.template segment<3>(9) = EulerRatesFromWorldOmega<T>(theta, omega_dot) +
                               EulerRateCurvature<T>(theta, omega, theta_dot) + two_alpha * theta_dot;
  return out;
}

using CoreVector = Eigen::Matrix<double, 12, 1>;
using CoreMatrix = Eigen::Matrix<double, 12, 12>;

// g = ∇_w (μᵀ SrbCore(w)) and H = ∇²_w (μᵀ SrbCore(w)) (symmetric; its (τ_c, f_int) block is zero because the core
// is affine there). Two independent routes to the same numbers:
//   SrbCoreLagrangianDerivatives          code generated by SymPy (mpc/codegen/generate_srb_core.py), the default;
//   SrbCoreLagrangianDerivativesAutodiff  forward-over-forward Eigen::AutoDiffScalar on SrbCore<T> (≈ 10× slower).
void SrbCoreLagrangianDerivatives(const CoreVector& w, const SrbConstants& c, const CoreVector& mu, CoreVector& g,
                                  CoreMatrix& H) noexcept;
void SrbCoreLagrangianDerivativesAutodiff(const CoreVector& w, const SrbConstants& c, const CoreVector& mu,
                                          CoreVector& g, CoreMatrix& H) noexcept;

// o = SrbCore(w) and its Jacobian J = ∂o/∂w, by the same two routes: SrbCoreJacobian (SymPy-generated, the
// default: the stage Jacobian's largest cost was this first-order forward mode) and SrbCoreJacobianAutodiff.
void SrbCoreJacobian(const CoreVector& w, const SrbConstants& c, CoreVector& o, CoreMatrix& J) noexcept;
void SrbCoreJacobianAutodiff(const CoreVector& w, const SrbConstants& c, CoreVector& o,
                             CoreMatrix& J) noexcept;

}  // namespace locomanip::mpc
