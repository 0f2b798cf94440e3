#include "locomanip/mpc/kinocentroidal/model.hpp"

#include <Eigen/Dense>
#include <stdexcept>

#include "locomanip/model/algorithms.hpp"
#include "locomanip/model/floating_arm.hpp"

namespace locomanip::mpc::kinocentroidal {

namespace {

using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNy, 1>>;
using Ad2 = Eigen::AutoDiffScalar<Eigen::Matrix<Ad, kNy, 1>>;
template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;

Mat3 Skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Rotational inertia of a point mass m at r about the origin (parallel-axis term).
Mat3 Shift(double m, const Vec3& r) {
  return m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
}

// CoM, locked inertia and arm columns of A_G with the trunk at the origin (trunk axes = world axes).
template <typename T>
KinoKinematics<T> ExtractKinematics(const model::Model<T, 4>& m, model::Data<T, 4>& data,
                                    const Eigen::Matrix<T, 4, 1>& q) noexcept {
  model::ConfigOf<T, 4> qq = model::Neutral<T, 4>();
  qq.template tail<4>() = q;
  model::CentroidalMomentumMatrix(m, data, qq);
  const T inv_m = T(1.0) / data.total_mass;
  KinoKinematics<T> K;
  K.c = data.p_WCcm;
  // A_G columns: v = (ṗ_WT_W, ω_WT_T, q̇); at the identity orientation ω_T is ω_W, so the ω block is I_G.
  K.I_bar = data.A_G.template block<3, 3>(0, 3) * inv_m;
  K.I_bar_inv = K.I_bar.inverse();
  K.A_k = data.A_G.template block<3, 4>(0, 6) * inv_m;
  K.A_l = data.A_G.template block<3, 4>(3, 6) * inv_m;
  return K;
}

// θ̇ = E_B(θ)⁻¹ ω_B for ZYX angles (model::EulerRatesToBodyAngularVelocity inverted in closed form).
template <typename T>
V3<T> EulerRates(const V3<T>& th, const V3<T>& w) noexcept {
  using std::cos;
  using std::sin;
  const T cr = cos(th(0)), sr = sin(th(0)), cp = cos(th(1)), sp = sin(th(1));
  const T s = sr * w(1) + cr * w(2);
  return V3<T>(w(0) + sp / cp * s, cr * w(1) - sr * w(2), s / cp);
}

// The nonlinear terms of the flow at y: o = (ṗ, θ̇, −c_W × F / M).
template <typename T>
Eigen::Matrix<T, 9, 1> Core(const Eigen::Matrix<T, kNy, 1>& y, const KinoKinematics<T>& K,
                            double M) noexcept {
  const V3<T> vG = y.template segment<3>(yi::kVG), kb = y.template segment<3>(yi::kK);
  const V3<T> p = y.template segment<3>(yi::kP), th = y.template segment<3>(yi::kTheta);
  const Eigen::Matrix<T, 4, 1> qd = y.template segment<4>(yi::kQd);
  const V3<T> F = y.template segment<3>(yi::kF);
  const M3<T> R = model::RotationZYX<T>(th);
  const V3<T> w = K.I_bar_inv * (R.transpose() * kb - K.A_k * qd);
  const V3<T> vo = R.transpose() * vG - K.A_l * qd - w.cross(K.c);
  const V3<T> cW = p + R * K.c;
  Eigen::Matrix<T, 9, 1> o;
  o.template head<3>() = R * vo;
  o.template segment<3>(3) = EulerRates<T>(th, w);
  o.template tail<3>() = cW.cross(F) * T(-1.0 / M);
  return o;
}

Eigen::Matrix<double, kNy, 1> CoreArgs(const StageVector& s) noexcept {
  Eigen::Matrix<double, kNy, 1> y;
  y.head<kNx>() = s.head<kNx>();
  y.segment<4>(yi::kQd) = s.segment<4>(kNx + ui::kQd);
  Vec3 F = Vec3::Zero();
  for (int l = 0; l < kNumFeet; ++l) F += s.segment<3>(kNx + ui::kF + 3 * l);
  y.segment<3>(yi::kF) = F;
  return y;
}

// Columns of s that core argument i stands for (F_j: the j-th component of every foot's force).
int CoreColumns(int i, int* cols) noexcept {
  if (i < kNx) {
    cols[0] = i;
    return 1;
  }
  if (i < yi::kF) {
    cols[0] = kNx + ui::kQd + (i - yi::kQd);
    return 1;
  }
  for (int l = 0; l < kNumFeet; ++l) cols[l] = kNx + ui::kF + 3 * l + (i - yi::kF);
  return kNumFeet;
}

// The q-derivatives of the kinematics (4 partials) as numbers over the 23 core arguments.
template <typename A4>
Ad Lift(const A4& a) noexcept {
  Ad r(a.value(), Eigen::Matrix<double, kNy, 1>::Zero());
  r.derivatives().template segment<4>(yi::kQ) = a.derivatives();
  return r;
}
template <typename A4x2>
Ad2 Lift2(const A4x2& a) noexcept {
  Ad2 r(Lift(a.value()));
  for (int i = 0; i < kNy; ++i) r.derivatives()(i) = Ad(0.0, Eigen::Matrix<double, kNy, 1>::Zero());
  for (int i = 0; i < 4; ++i) r.derivatives()(yi::kQ + i) = Lift(a.derivatives()(i));
  return r;
}
template <typename From, typename To, typename F>
KinoKinematics<To> LiftKinematics(const KinoKinematics<From>& k, F lift) noexcept {
  KinoKinematics<To> o;
  for (int i = 0; i < 3; ++i) {
    o.c(i) = lift(k.c(i));
    for (int j = 0; j < 3; ++j) {
      o.I_bar(i, j) = lift(k.I_bar(i, j));
      o.I_bar_inv(i, j) = lift(k.I_bar_inv(i, j));
    }
    for (int j = 0; j < 4; ++j) {
      o.A_k(i, j) = lift(k.A_k(i, j));
      o.A_l(i, j) = lift(k.A_l(i, j));
    }
  }
  return o;
}

}  // namespace

KinoModel::KinoModel(const model::RobotDescription& d) : srb_(model::ComputeSrbParameters(d)) {
  if (!srb_.R_TB.isApprox(Mat3::Identity(), 1e-12)) {
    throw std::invalid_argument(d.source +
                                ": the arm base frame must be aligned with the trunk frame (R_TB = 1)");
  }
  // The arm model with its floating base at Bo, re-rooted at the trunk origin (R_TB = 1: a pure offset), and
  // the trunk + legs at the nominal stance (the SRB of model/srb.hpp) welded into the base link.
  tree_ = model::BuildArmModel(d);
  const Vec3 o = srb_.p_TBo_T;
  for (int k = 1; k <= 4; ++k)
    if (tree_.parent[k] == 0) tree_.p_PL[k] += o;
  for (auto& f : tree_.frames)
    if (f.link == 0) f.p_LF += o;
  const double m0 = tree_.mass[0], ms = srb_.mass;
  const Vec3 c0 = tree_.com_L[0] + o, cs = srb_.p_TC_T;
  const Vec3 c = (m0 * c0 + ms * cs) / (m0 + ms);
  tree_.inertia_L[0] = tree_.inertia_L[0] + Shift(m0, c0 - c) + srb_.I_C_T + Shift(ms, cs - c);
  tree_.mass[0] = m0 + ms;
  tree_.com_L[0] = c;
  mass_ = tree_.TotalMass();
  gravity_ = tree_.gravity_W;
  for (int j = 0; j < 4; ++j) velocity_limit_(j) = tree_.velocity[j];
  tree_ad_ = tree_.Cast<Ad4>();
  tree_ad2_ = tree_.Cast<Ad4x2>();
}

KinoKinematics<double> KinoModel::Kinematics(const Vec4& q) const noexcept {
  return ExtractKinematics<double>(tree_, data_, q);
}

void KinoModel::BaseTwist(const State& x, const Vec4& qd, Vec3* omega_T, Vec3* p_dot) const noexcept {
  const KinoKinematics<double> K = Kinematics(x.segment<4>(xi::kQ));
  const Mat3 R = model::RotationZYX<double>(x.segment<3>(xi::kTheta));
  const Vec3 w = K.I_bar_inv * (R.transpose() * x.segment<3>(xi::kK) - K.A_k * qd);
  const Vec3 vo = R.transpose() * x.segment<3>(xi::kVG) - K.A_l * qd - w.cross(K.c);
  *omega_T = w;
  *p_dot = R * vo;
}

void KinoModel::MomentumFromVelocity(const Vec3& theta, const Vec4& q, const Vec3& p_dot, const Vec3& omega_W,
                                     const Vec4& qd, Vec3* v_G, Vec3* k_bar) const noexcept {
  const KinoKinematics<double> K = Kinematics(q);
  const Mat3 R = model::RotationZYX<double>(theta);
  const Vec3 w = R.transpose() * omega_W, vo = R.transpose() * p_dot;
  *v_G = R * (vo + w.cross(K.c) + K.A_l * qd);
  *k_bar = R * (K.I_bar * w + K.A_k * qd);
}

State KinoModel::Flow(const State& x, const Input& u, const FootPositions& feet) const noexcept {
  StageVector s;
  s << x, u;
  const Eigen::Matrix<double, kNy, 1> y = CoreArgs(s);
  const Eigen::Matrix<double, 9, 1> o = Core<double>(y, Kinematics(x.segment<4>(xi::kQ)), mass_);
  Vec3 torque = Vec3::Zero();
  for (int l = 0; l < kNumFeet; ++l) torque += feet[l].cross(u.segment<3>(ui::kF + 3 * l));
  State xd;
  xd.segment<3>(xi::kVG) = y.segment<3>(yi::kF) / mass_ + gravity_;
  xd.segment<3>(xi::kK) = torque / mass_ + o.tail<3>();
  xd.segment<3>(xi::kP) = o.head<3>();
  xd.segment<3>(xi::kTheta) = o.segment<3>(3);
  xd.segment<4>(xi::kQ) = u.segment<4>(ui::kQd);
  return xd;
}

void KinoModel::StageRowsAt(const StageVector& s, const State& x_next, const FootPositions& feet, double Ts,
                            double mu, StageRows& c) const noexcept {
  const State x = s.head<kNx>();
  const Input u = s.tail<kNu>();
  c.head<kNx>() = x_next - x - Ts * Flow(x, u, feet);
  for (int l = 0; l < kNumFeet; ++l) {
    const Vec3 f = u.segment<3>(ui::kF + 3 * l);
    c.segment<4>(kNx + 4 * l) << f.x() - mu * f.z(), -f.x() - mu * f.z(), f.y() - mu * f.z(),
        -f.y() - mu * f.z();
  }
}

void KinoModel::StageJacobianAt(const StageVector& s, const FootPositions& feet, double Ts, double mu,
                                StageJacobian& J) const noexcept {
  J.setZero();
  // Linear parts: −1 on x_k, momentum rates linear in f, q̇ rows.
  J.block<kNx, kNx>(0, 0) = -Eigen::Matrix<double, kNx, kNx>::Identity();
  for (int l = 0; l < kNumFeet; ++l) {
    const int col = kNx + ui::kF + 3 * l;
    J.block<3, 3>(xi::kVG, col) -= Ts / mass_ * Mat3::Identity();
    J.block<3, 3>(xi::kK, col) -= Ts / mass_ * Skew(feet[l]);
  }
  J.block<4, 4>(xi::kQ, kNx + ui::kQd) -= Ts * Eigen::Matrix4d::Identity();
  // Nonlinear core by forward-mode AD over its 23 arguments, the kinematics by AD over q.
  const Eigen::Matrix<double, kNy, 1> yv = CoreArgs(s);
  Eigen::Matrix<Ad, kNy, 1> y;
  for (int i = 0; i < kNy; ++i) y(i) = Ad(yv(i), kNy, i);
  Eigen::Matrix<Ad4, 4, 1> q;
  for (int i = 0; i < 4; ++i) q(i) = Ad4(yv(yi::kQ + i), 4, i);
  const KinoKinematics<Ad4> K4 = ExtractKinematics<Ad4>(tree_ad_, data_ad_, q);
  const KinoKinematics<Ad> K = LiftKinematics<Ad4, Ad>(K4, [](const Ad4& a) { return Lift(a); });
  const Eigen::Matrix<Ad, 9, 1> o = Core<Ad>(y, K, mass_);
  // o rows → constraint rows: ṗ → p rows, θ̇ → θ rows, −c_W × F / M → k̄ rows.
  const int row_of[9] = {xi::kP,         xi::kP + 1, xi::kP + 2, xi::kTheta, xi::kTheta + 1,
                         xi::kTheta + 2, xi::kK,     xi::kK + 1, xi::kK + 2};
  int cols[kNumFeet];
  for (int r = 0; r < 9; ++r) {
    for (int i = 0; i < kNy; ++i) {
      const double d = o(r).derivatives()(i);
      if (d == 0.0) continue;
      const int n = CoreColumns(i, cols);
      for (int a = 0; a < n; ++a) J(row_of[r], cols[a]) -= Ts * d;
    }
  }
  // Friction pyramid rows.
  for (int l = 0; l < kNumFeet; ++l) {
    const int row = kNx + 4 * l, col = kNx + ui::kF + 3 * l;
    J.block<4, 3>(row, col) << 1, 0, -mu, -1, 0, -mu, 0, 1, -mu, 0, -1, -mu;
  }
}

void KinoModel::StageHessianAt(const StageVector& s, double Ts, const StageRows& lambda,
                               StageHessian& H) const noexcept {
  H.setZero();
  const Eigen::Matrix<double, kNy, 1> yv = CoreArgs(s);
  const Eigen::Matrix<double, kNy, 1> zero = Eigen::Matrix<double, kNy, 1>::Zero();
  Eigen::Matrix<Ad2, kNy, 1> y;
  for (int i = 0; i < kNy; ++i) {
    y(i) = Ad2(Ad(yv(i), kNy, i));
    for (int j = 0; j < kNy; ++j) y(i).derivatives()(j) = Ad(i == j ? 1.0 : 0.0, zero);
  }
  Eigen::Matrix<Ad4x2, 4, 1> q;
  for (int i = 0; i < 4; ++i) {
    q(i) = Ad4x2(Ad4(yv(yi::kQ + i), 4, i));
    for (int j = 0; j < 4; ++j) q(i).derivatives()(j) = Ad4(i == j ? 1.0 : 0.0, Eigen::Vector4d::Zero());
  }
  const KinoKinematics<Ad4x2> K4 = ExtractKinematics<Ad4x2>(tree_ad2_, data_ad2_, q);
  const KinoKinematics<Ad2> K = LiftKinematics<Ad4x2, Ad2>(K4, [](const Ad4x2& a) { return Lift2(a); });
  const Eigen::Matrix<Ad2, 9, 1> o = Core<Ad2>(y, K, mass_);
  const int row_of[9] = {xi::kP,         xi::kP + 1, xi::kP + 2, xi::kTheta, xi::kTheta + 1,
                         xi::kTheta + 2, xi::kK,     xi::kK + 1, xi::kK + 2};
  // L = Σ_r (−Ts λ_row(r)) o_r: the only curved part of λᵀ c_k.
  Ad2 L(Ad(0.0, zero));
  for (int i = 0; i < kNy; ++i) L.derivatives()(i) = Ad(0.0, zero);
  for (int r = 0; r < 9; ++r) L += (-Ts * lambda(row_of[r])) * o(r);
  int ci[kNumFeet], cj[kNumFeet];
  for (int i = 0; i < kNy; ++i) {
    const int ni = CoreColumns(i, ci);
    for (int j = 0; j < kNy; ++j) {
      const double h = L.derivatives()(i).derivatives()(j);
      if (h == 0.0) continue;
      const int nj = CoreColumns(j, cj);
      for (int a = 0; a < ni; ++a)
        for (int b = 0; b < nj; ++b) H(ci[a], cj[b]) += h;
    }
  }
}

}  // namespace locomanip::mpc::kinocentroidal
