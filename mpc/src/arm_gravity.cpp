#include "locomanip/mpc/arm_gravity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomanip::mpc {

namespace {
// d^n/dx^n sin(x) and cos(x) from (sin x, cos x).
inline double DSin(int n, double s, double c) noexcept {
  switch (n & 3) {
    case 0:
      return s;
    case 1:
      return c;
    case 2:
      return -s;
    default:
      return -c;
  }
}
inline double DCos(int n, double s, double c) noexcept {
  return DSin(n + 1, s, c);
}
}  // namespace

ArmGravity::ArmGravity(const model::Model<double, 4>& arm_model) : model_(arm_model), data_(model_) {
  for (int k = 1; k < model_.kNumLinks; ++k) {
    if (model_.parent[k] != k - 1)
      throw std::invalid_argument("ArmGravity: the arm model must be a serial chain");
  }
  const Vec3 g = model_.gravity_W;
  if (std::abs(g.x()) > 0.0 || std::abs(g.y()) > 0.0 || !(g.z() < 0.0)) {
    throw std::invalid_argument("ArmGravity: gravity must point along −z of the world");
  }
  g_ = -g.z();
  total_mass_ = model_.TotalMass();
}

void ArmGravity::Kinematics(const ArmVector& q) noexcept {
  model::ConfigOf<double, 4> qf = model::Neutral<double, 4>();
  qf.tail<4>() = q.tail<4>();
  model::ForwardKinematics(model_, data_, qf);  // base at the origin: every placement is in base axes
  std::array<Vec3, 5> com{};
  kin_.h.setZero();
  for (int k = 0; k < 5; ++k) {
    com[k] = data_.p_WL[k] + data_.R_WL[k] * model_.com_L[k];
    kin_.h += model_.mass[k] * com[k];
  }
  for (int j = 0; j < 4; ++j) {
    const int link = j + 1;
    kin_.axis[j] = data_.R_WL[link] * model_.axis_L[link];
    const Vec3& o = data_.p_WL[link];
    Vec3 w = Vec3::Zero();
    for (int k = link; k < 5; ++k) w += model_.mass[k] * (com[k] - o);
    kin_.moment[j] = w;
  }
}

void ArmGravity::JointDerivatives() noexcept {
  for (int j = 0; j < 4; ++j) dh_[j] = kin_.axis[j].cross(kin_.moment[j]);
  for (int a = 0; a < 4; ++a) {
    for (int b = a; b < 4; ++b) {
      d2h_[a][b] = kin_.axis[a].cross(kin_.axis[b].cross(kin_.moment[b]));
      d2h_[b][a] = d2h_[a][b];
    }
  }
}

const ArmGravity::CacheEntry* ArmGravity::Find(const ArmVector& q) const noexcept {
  // Newest first: the matching entry is usually one horizon (N stages) back.
  for (int n = 1; n <= kCacheSize; ++n) {
    const CacheEntry& e = cache_[(next_ - n + kCacheSize) % kCacheSize];
    if (!e.valid) break;
    if (e.q == q) return &e;  // exact equality: the same inputs give the same bits
  }
  return nullptr;
}

void ArmGravity::Remember(const ArmVector& q, const ArmVector& G, const ArmMatrix& dG) noexcept {
  CacheEntry& e = cache_[next_];
  e.q = q;
  e.G = G;
  e.dG = dG;
  e.kin = kin_;
  e.valid = true;
  next_ = (next_ + 1) % kCacheSize;
}

void ArmGravity::EvaluateAndRemember(const ArmVector& q, ArmVector& G, ArmMatrix& dG_dq) noexcept {
  Kinematics(q);
  JointDerivatives();
  Angles(q);
  GravityAndJacobian(G, dG_dq);
  Remember(q, G, dG_dq);
}

void ArmGravity::Compute(const ArmVector& q, ArmVector& G, ArmMatrix& dG_dq) noexcept {
  if (const CacheEntry* e = Find(q)) {
    G = e->G;
    dG_dq = e->dG;
    return;
  }
  EvaluateAndRemember(q, G, dG_dq);
}

void ArmGravity::Compute(const ArmVector& q, const ArmVector& rho, ArmVector& G, ArmMatrix& dG_dq,
                         ArmMatrix& hess) noexcept {
  if (const CacheEntry* e = Find(q)) {
    kin_ = e->kin;
    G = e->G;
    dG_dq = e->dG;
    JointDerivatives();
    Angles(q);
  } else {
    EvaluateAndRemember(q, G, dG_dq);
  }
  SecondDerivative(rho, hess);
}

void ArmGravity::Angles(const ArmVector& q) noexcept {
  const double sr = std::sin(q(3)), cr = std::cos(q(3)), sp = std::sin(q(4)), cp = std::cos(q(4));
  // U[nr][np] = ∂^nr_roll ∂^np_pitch u, u = g (−sin ϑ, cos ϑ sin φ, cos ϑ cos φ).
  for (int nr = 0; nr < 4; ++nr) {
    for (int np = 0; np + nr < 4; ++np) {
      U_[nr][np] = g_ * Vec3(nr == 0 ? -DSin(np, sp, cp) : 0.0, DCos(np, sp, cp) * DSin(nr, sr, cr),
                             DCos(np, sp, cp) * DCos(nr, sr, cr));
    }
  }
}

// Coordinates: 0..2 p_b (V is linear in p_b), 3 roll, 4 pitch, 5 yaw (V does not depend on it), 6..9 q_s.
// ∂V over roll^nr pitch^np and the joints β is U[nr][np] · ∂^β h.
void ArmGravity::GravityAndJacobian(ArmVector& G, ArmMatrix& dG) const noexcept {
  G.setZero();
  G(2) = total_mass_ * g_;  // ∂V/∂p_b = −M g_W
  G(3) = U_[1][0].dot(kin_.h);
  G(4) = U_[0][1].dot(kin_.h);
  dG.setZero();
  dG(3, 3) = U_[2][0].dot(kin_.h);
  dG(3, 4) = dG(4, 3) = U_[1][1].dot(kin_.h);
  dG(4, 4) = U_[0][2].dot(kin_.h);
  for (int j = 0; j < 4; ++j) {
    G(6 + j) = U_[0][0].dot(dh_[j]);
    dG(3, 6 + j) = dG(6 + j, 3) = U_[1][0].dot(dh_[j]);
    dG(4, 6 + j) = dG(6 + j, 4) = U_[0][1].dot(dh_[j]);
    for (int i = j; i < 4; ++i) dG(6 + i, 6 + j) = dG(6 + j, 6 + i) = U_[0][0].dot(d2h_[i][j]);
  }
}

// ∇²(ρᵀG) = Σ_c ρ_c ∂_c∇²V = ∇²(D_ρV), D_ρ = ρ_roll ∂_roll + ρ_pitch ∂_pitch + Σ_c ρ_{6+c} ∂_{q_c}
// (yaw and p_b do not enter the third derivatives). With V = u · h, D_ρV = (D_ρ u) · h + u · (D_ρ h), so
// every entry is two dot products: the angle part through uρ[nr][np] = ∂^nr_roll ∂^np_pitch D_ρu =
// ρ_roll U[nr+1][np] + ρ_pitch U[nr][np+1], the joint part through D_ρh = Σ_c ρ_c ∂h/∂q_c and its joint
// derivatives (the third derivative of h for sorted a ≤ b ≤ c is a_a × ∂²h/∂q_b∂q_c). ≈ 0.6 k flops, where
// summing the 126 third partials one by one took ≈ 5 k.
void ArmGravity::SecondDerivative(const ArmVector& rho, ArmMatrix& hess) const noexcept {
  const double rr = rho(3), rp = rho(4);
  std::array<std::array<Vec3, 3>, 3> ur{};
  for (int nr = 0; nr < 3; ++nr)
    for (int np = 0; np + nr < 3; ++np) ur[nr][np] = rr * U_[nr + 1][np] + rp * U_[nr][np + 1];
  Vec3 hr = Vec3::Zero();  // D_ρ h (joint part)
  std::array<Vec3, 4> dhr;  // ∂/∂q_j D_ρ h (Eigen's value-initialisation does not zero)
  dhr.fill(Vec3::Zero());
  std::array<std::array<Vec3, 4>, 4> d2hr;  // ∂²/∂q_i∂q_j D_ρ h, i ≤ j (assigned below)
  for (int c = 0; c < 4; ++c) {
    const double r = rho(6 + c);
    hr += r * dh_[c];
    for (int j = 0; j < 4; ++j) dhr[j] += r * d2h_[j][c];
  }
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      Vec3 s = Vec3::Zero();
      for (int c = 0; c < 4; ++c) {
        // Sort (i, j, c) with i ≤ j: the smallest index carries the outer axis.
        const int a = std::min(i, c), b = c < i ? i : std::min(j, c), e = std::max(j, c);
        s += rho(6 + c) * kin_.axis[a].cross(d2h_[b][e]);
      }
      d2hr[i][j] = s;
    }
  }
  hess.setZero();
  hess(3, 3) = U_[2][0].dot(hr) + ur[2][0].dot(kin_.h);
  hess(3, 4) = hess(4, 3) = U_[1][1].dot(hr) + ur[1][1].dot(kin_.h);
  hess(4, 4) = U_[0][2].dot(hr) + ur[0][2].dot(kin_.h);
  for (int j = 0; j < 4; ++j) {
    hess(3, 6 + j) = hess(6 + j, 3) = U_[1][0].dot(dhr[j]) + ur[1][0].dot(dh_[j]);
    hess(4, 6 + j) = hess(6 + j, 4) = U_[0][1].dot(dhr[j]) + ur[0][1].dot(dh_[j]);
    for (int i = 0; i <= j; ++i)
      hess(6 + i, 6 + j) = hess(6 + j, 6 + i) = U_[0][0].dot(d2hr[i][j]) + ur[0][0].dot(d2h_[i][j]);
  }
}

}  // namespace locomanip::mpc
