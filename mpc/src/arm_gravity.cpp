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
  h_.setZero();
  for (int k = 0; k < 5; ++k) {
    com[k] = data_.p_WL[k] + data_.R_WL[k] * model_.com_L[k];
    h_ += model_.mass[k] * com[k];
  }
  for (int j = 0; j < 4; ++j) {
    const int link = j + 1;
    axis_[j] = data_.R_WL[link] * model_.axis_L[link];
    const Vec3& o = data_.p_WL[link];
    Vec3 w = Vec3::Zero();
    for (int k = link; k < 5; ++k) w += model_.mass[k] * (com[k] - o);
    moment_[j] = w;
    dh_[j] = axis_[j].cross(w);
  }
  for (int a = 0; a < 4; ++a) {
    for (int b = a; b < 4; ++b) {
      d2h_[a][b] = axis_[a].cross(axis_[b].cross(moment_[b]));
      d2h_[b][a] = d2h_[a][b];
    }
  }
}

void ArmGravity::Compute(const ArmVector& q, ArmVector& G, ArmMatrix& dG_dq) noexcept {
  // Newest first: the matching entry is usually one horizon (N stages) back.
  for (int n = 1; n <= kCacheSize; ++n) {
    const CacheEntry& e = cache_[(next_ - n + kCacheSize) % kCacheSize];
    if (!e.valid) break;
    if (e.q == q) {  // exact equality: the same inputs give the same bits
      G = e.G;
      dG_dq = e.dG;
      return;
    }
  }
  ArmMatrix unused;
  ComputeImpl(q, nullptr, G, dG_dq, unused);
  CacheEntry& e = cache_[next_];
  e.q = q;
  e.G = G;
  e.dG = dG_dq;
  e.valid = true;
  next_ = (next_ + 1) % kCacheSize;
}

void ArmGravity::Compute(const ArmVector& q, const ArmVector& rho, ArmVector& G, ArmMatrix& dG_dq,
                         ArmMatrix& hess) noexcept {
  ComputeImpl(q, &rho, G, dG_dq, hess);
}

void ArmGravity::ComputeImpl(const ArmVector& q, const ArmVector* rho, ArmVector& G, ArmMatrix& dG,
                             ArmMatrix& hess) noexcept {
  Kinematics(q);
  const double sr = std::sin(q(3)), cr = std::cos(q(3)), sp = std::sin(q(4)), cp = std::cos(q(4));
  // U[nr][np] = ∂^nr_roll ∂^np_pitch u, u = g (−sin ϑ, cos ϑ sin φ, cos ϑ cos φ).
  std::array<std::array<Vec3, 4>, 4> U{};
  for (int nr = 0; nr < 4; ++nr) {
    for (int np = 0; np + nr < 4; ++np) {
      U[nr][np] = g_ * Vec3(nr == 0 ? -DSin(np, sp, cp) : 0.0, DCos(np, sp, cp) * DSin(nr, sr, cr),
                            DCos(np, sp, cp) * DCos(nr, sr, cr));
    }
  }
  // ∂V over a multiset of coordinate indices (3 = roll, 4 = pitch, 5 = yaw, 6..9 = q_s), |multiset| ≤ 3.
  auto derivative = [&](const int* idx, int n) -> double {
    int nr = 0, np = 0, nj = 0;
    std::array<int, 3> joints{};
    for (int i = 0; i < n; ++i) {
      if (idx[i] == 3)
        ++nr;
      else if (idx[i] == 4)
        ++np;
      else if (idx[i] == 5)
        return 0.0;  // V does not depend on yaw
      else
        joints[nj++] = idx[i] - 6;
    }
    // Partial derivatives commute: sort the joint indices (at most three).
    if (nj > 1 && joints[0] > joints[1]) std::swap(joints[0], joints[1]);
    if (nj > 2 && joints[1] > joints[2]) std::swap(joints[1], joints[2]);
    if (nj > 2 && joints[0] > joints[1]) std::swap(joints[0], joints[1]);
    Vec3 dh;
    switch (nj) {
      case 0:
        dh = h_;
        break;
      case 1:
        dh = dh_[joints[0]];
        break;
      case 2:
        dh = d2h_[joints[0]][joints[1]];
        break;
      default:
        dh = axis_[joints[0]].cross(axis_[joints[1]].cross(axis_[joints[2]].cross(moment_[joints[2]])));
        break;
    }
    return U[nr][np].dot(dh);
  };

  G.setZero();
  G(2) = total_mass_ * g_;  // ∂V/∂p_b = −M g_W
  dG.setZero();
  for (int i = 3; i < 10; ++i) {
    G(i) = derivative(&i, 1);
    for (int j = i; j < 10; ++j) {
      const int ij[2] = {i, j};
      dG(i, j) = dG(j, i) = derivative(ij, 2);
    }
  }
  if (rho == nullptr) return;
  hess.setZero();
  for (int a = 3; a < 10; ++a) {
    if (a == 5) continue;
    for (int b = a; b < 10; ++b) {
      if (b == 5) continue;
      double s = 0.0;
      for (int c = 3; c < 10; ++c) {
        if (c == 5 || (*rho)(c) == 0.0) continue;
        const int abc[3] = {a, b, c};
        s += (*rho)(c)*derivative(abc, 3);
      }
      hess(a, b) = hess(b, a) = s;
    }
  }
}

}  // namespace locomanip::mpc
