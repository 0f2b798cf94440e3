#include "wbc/whole_body/whole_body_controller.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "locomanip/model/algorithms.hpp"

namespace locomanip::wbc {

namespace {
constexpr const char* kFeet[4] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("WbcConfig: " + what);
}

// log(R) as a rotation vector (axis · angle), robust at small and at π angles (Eigen's AngleAxis).
Eigen::Vector3d Log(const Eigen::Matrix3d& R) noexcept {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The trunk orientation R = R(quat_WB) of a configuration (q(3..6) = w, x, y, z).
template <typename Q>
Eigen::Matrix3d TrunkRotation(const Q& q) noexcept {
  const Eigen::Quaterniond quat(q(3), q(4), q(5), q(6));
  return quat.normalized().toRotationMatrix();
}
}  // namespace

// Column offsets of z = (v̇, τ, f, δ): v̇ at 0, τ at nv, the stance forces at nv + 12.
template <int NJ>
WholeBodyQp<NJ>::WholeBodyQp(const model::Model<double, NJ>& robot, const Eigen::Vector3d& r_TC_T,
                             const WbcConfig& config, const Eigen::Vector3d& r_TBo_T)
    : model_(robot), data_(model_), r_TC_T_(r_TC_T), r_TBo_T_(r_TBo_T), config_(config) {
  Require(config_.gamma_torque > 0, "gamma_torque must be > 0, got " + std::to_string(config_.gamma_torque));
  Require(config_.gamma_force > 0, "gamma_force must be > 0, got " + std::to_string(config_.gamma_force));
  Require(config_.gamma_defect > 0, "gamma_defect must be > 0, got " + std::to_string(config_.gamma_defect));
  Require(config_.regularization >= 0, "regularization must be ≥ 0");
  Require(config_.friction > 0 && config_.friction < 2, "friction must be in (0, 2), got " +
                                                            std::to_string(config_.friction));
  Require(config_.fz_min >= 0 && config_.fz_max > config_.fz_min, "need 0 ≤ fz_min < fz_max");
  for (const WbcGains* g : {&config_.com, &config_.orientation, &config_.swing})
    Require(g->kp >= 0 && g->kd >= 0, "gains must be ≥ 0");
  for (int i = 0; i < 12; ++i) {
    double& lim = config_.torque_limit[static_cast<std::size_t>(i)];
    if (lim <= 0) lim = model_.effort[static_cast<std::size_t>(i)];
    Require(lim > 0, "no torque limit for leg joint " + std::to_string(i) + " (config 0 and model effort 0)");
  }
  for (int l = 0; l < 4; ++l) foot_frames_[static_cast<std::size_t>(l)] = model_.FrameId(kFeet[l]);
  qp_ = QpProblem(QpDims{kNumVariables, kNumEqualities, kNumInequalities});
  solver_.Configure(QpDims{kNumVariables, kNumEqualities, kNumInequalities});
}

template <int NJ>
void WholeBodyQp<NJ>::FillCost(const WbcInput& in, int trunk_defect, const std::array<int, 4>& col) noexcept {
  constexpr int kAcc = 0, kTorque = kNv;
  auto H = qp_.H();
  auto g = qp_.g();
  for (int i = 0; i < kNv; ++i) H(kAcc + i, kAcc + i) = config_.regularization;
  for (int i = 0; i < 12; ++i) H(kTorque + i, kTorque + i) = config_.gamma_torque;
  for (int l = 0; l < 4; ++l) {
    const int c0 = col[static_cast<std::size_t>(l)];
    if (in.stance[static_cast<std::size_t>(l)]) {
      for (int a = 0; a < 3; ++a) {
        H(c0 + a, c0 + a) = config_.gamma_force;
        g(c0 + a) = -config_.gamma_force * in.force[static_cast<std::size_t>(l)](a);
      }
    } else {
      for (int a = 0; a < 3; ++a) H(c0 + a, c0 + a) = config_.gamma_defect;
    }
  }
  for (int i = 0; i < 6; ++i) H(trunk_defect + i, trunk_defect + i) = config_.gamma_defect;
}

template <int NJ>
int WholeBodyQp<NJ>::FillDynamicsAndContacts(const WbcInput& in, const std::array<int, 4>& col) noexcept {
  constexpr int kAcc = 0, kTorque = kNv;
  auto A = qp_.A_eq();
  auto b = qp_.b_eq();
  // Dynamics rows 0..nv−1: M v̇ − S_legsᵀ τ − Σ J_ℓᵀ f_ℓ = S_armᵀ τ_a − h (full) or J_Boᵀ λ − h (locomotion).
  A.template block<kNv, kNv>(0, kAcc) = data_.mass_matrix;
  for (int i = 0; i < 12; ++i) A(6 + i, kTorque + i) = -1.0;
  b.template head<kNv>() = -data_.nle;
  if constexpr (kArmInModel) {
    b.template segment<4>(18) += in.arm_torque;
  } else {
    // J_Boᵀ λ: the force as is on the translation rows (v's base velocity is world-frame), and its moment
    // about the trunk origin in trunk axes on the rotation rows (v's angular velocity is ω_B).
    const Eigen::Matrix3d R = TrunkRotation(q_);
    const Eigen::Vector3d f_T = R.transpose() * in.arm_wrench.head<3>();
    b.template head<3>() += in.arm_wrench.head<3>();
    b.template segment<3>(3) += r_TBo_T_.cross(f_T) + R.transpose() * in.arm_wrench.tail<3>();
  }
  int row = kNv;
  for (int l = 0; l < 4; ++l) {
    if (!in.stance[static_cast<std::size_t>(l)]) continue;
    const int c0 = col[static_cast<std::size_t>(l)];
    A.template block<kNv, 3>(0, c0) = -J_foot_[l].transpose();
    // No slip: J_ℓ v̇ = −J̇_ℓ v.
    A.template block<3, kNv>(row, kAcc) = J_foot_[l];
    b.template segment<3>(row) = -bias_foot_[l];
    row += 3;
  }
  return row;
}

template <int NJ>
int WholeBodyQp<NJ>::FillTrunkOutputs(const WbcInput& in, int row, int trunk_defect) noexcept {
  constexpr int kAcc = 0;
  auto A = qp_.A_eq();
  auto b = qp_.b_eq();
  // Orientation of the trunk R = R(quat_WB); ω_W = R ω_B.
  const Eigen::Matrix3d R = TrunkRotation(q_);
  const Eigen::Vector3d omega_W = R * v_.template segment<3>(3);
  const Eigen::Vector3d r_TC_W = R * r_TC_T_;
  const Eigen::Vector3d p_C = q_.template head<3>() + r_TC_W;
  const Eigen::Vector3d v_C = v_.template head<3>() + omega_W.cross(r_TC_W);
  y_c_ = p_C - in.com_position;
  const Eigen::Vector3d yd_c = v_C - in.com_velocity;
  // CoM rows: p̈_C = p̈_T − R [r_TC]× ω̇_B + ω × (ω × r) ;  p̈_C − δ = p̈_des − K_D ẏ − K_P y.
  A.template block<3, 3>(row, kAcc) = Eigen::Matrix3d::Identity();
  A.template block<3, 3>(row, kAcc + 3) = -R * model::Skew<double>(r_TC_T_);
  for (int a = 0; a < 3; ++a) A(row + a, trunk_defect + a) = -1.0;
  b.template segment<3>(row) = in.com_acceleration - config_.com.kd * yd_c - config_.com.kp * y_c_ -
                               omega_W.cross(omega_W.cross(r_TC_W));
  row += 3;
  // Orientation rows: ω̇_W = R ω̇_B (ω_W × ω_W = 0);  ω̇_W − δ = ω̇_des − K_D (ω − ω_des) − K_P e.
  e_ = in.rotation * Log(in.rotation.transpose() * R);
  A.template block<3, 3>(row, kAcc + 3) = R;
  for (int a = 0; a < 3; ++a) A(row + a, trunk_defect + 3 + a) = -1.0;
  b.template segment<3>(row) = in.angular_acceleration -
                               config_.orientation.kd * (omega_W - in.angular_velocity) -
                               config_.orientation.kp * e_;
  return row + 3;
}

template <int NJ>
void WholeBodyQp<NJ>::FillSwingOutputs(const WbcInput& in, int row, const std::array<int, 4>& col) noexcept {
  constexpr int kAcc = 0;
  auto A = qp_.A_eq();
  auto b = qp_.b_eq();
  // Swing feet: J_ℓ v̇ + J̇_ℓ v − δ_ℓ = a_des − K_D (ṗ − ṗ_des) − K_P (p − p_des).
  for (int l = 0; l < 4; ++l) {
    if (in.stance[static_cast<std::size_t>(l)]) continue;
    const auto L = static_cast<std::size_t>(l);
    const int c0 = col[L];
    const Eigen::Vector3d p = model::FramePosition(model_, data_, foot_frames_[L]);
    const Eigen::Vector3d pd = J_foot_[l] * v_;
    A.template block<3, kNv>(row, kAcc) = J_foot_[l];
    for (int a = 0; a < 3; ++a) A(row + a, c0 + a) = -1.0;
    b.template segment<3>(row) = in.swing_acceleration[L] - bias_foot_[l] -
                                 config_.swing.kd * (pd - in.swing_velocity[L]) -
                                 config_.swing.kp * (p - in.swing_position[L]);
    row += 3;
  }
}

template <int NJ>
void WholeBodyQp<NJ>::FillBounds(const WbcInput& in, const std::array<int, 4>& col) noexcept {
  constexpr int kTorque = kNv;
  auto C = qp_.C();
  auto cl = qp_.c_lower();
  auto cu = qp_.c_upper();
  auto zl = qp_.z_lower();
  auto zu = qp_.z_upper();
  // Bounds: torques, normal forces; friction pyramid rows.
  for (int i = 0; i < 12; ++i) {
    zl(kTorque + i) = -config_.torque_limit[static_cast<std::size_t>(i)];
    zu(kTorque + i) = config_.torque_limit[static_cast<std::size_t>(i)];
  }
  int irow = 0;
  const double mu = config_.friction;
  for (int l = 0; l < 4; ++l) {
    if (!in.stance[static_cast<std::size_t>(l)]) continue;
    const int c0 = col[static_cast<std::size_t>(l)];
    zl(c0 + 2) = config_.fz_min;
    zu(c0 + 2) = config_.fz_max;
    for (int a = 0; a < 2; ++a) {  // −μ f_z ≤ f_a ≤ μ f_z  as  f_a − μ f_z ≤ 0  and  f_a + μ f_z ≥ 0
      C(irow, c0 + a) = 1.0;
      C(irow, c0 + 2) = -mu;
      cu(irow) = 0.0;
      ++irow;
      C(irow, c0 + a) = 1.0;
      C(irow, c0 + 2) = mu;
      cl(irow) = 0.0;
      ++irow;
    }
  }
}

template <int NJ>
QpStatus WholeBodyQp<NJ>::Compute(const WbcInput& in, WbcOutput* out) noexcept {
  constexpr int kAcc = 0, kTorque = kNv, kForce = kNv + 12;
  // The model's coordinates are the full state's first 7 + NJ / 6 + NJ entries (trunk, then legs, then arm).
  q_ = in.q.template head<7 + NJ>();
  v_ = in.v.template head<kNv>();
  model::ForwardKinematics(model_, data_, q_, v_);
  model::Crba(model_, data_, q_);
  model::NonLinearEffects(model_, data_, q_, v_);

  int n_st = 0;
  for (int l = 0; l < 4; ++l) {
    model::FramePointJacobian(model_, data_, foot_frames_[static_cast<std::size_t>(l)], J_foot_[l]);
    bias_foot_[l] = model::FrameAccelerationBias(model_, data_, foot_frames_[static_cast<std::size_t>(l)])
                        .template tail<3>();
    if (in.stance[static_cast<std::size_t>(l)]) ++n_st;
  }
  const int n_ineq = 4 * n_st;
  qp_.Resize(kNumVariables, kNumEqualities, n_ineq);
  qp_.Clear();

  // Column layout after v̇ and τ: the stance forces in leg order, then the 6 trunk defects, then 3 defects per
  // swing foot in leg order (3·n_st + 6 + 3·n_sw = 18 columns whatever the contact).
  const int trunk_defect = kForce + 3 * n_st;
  std::array<int, 4> col{};  // first column of foot ℓ's force (stance) or defect (swing)
  {
    int fc = kForce, dc = trunk_defect + 6;
    for (int l = 0; l < 4; ++l) {
      int& next = in.stance[static_cast<std::size_t>(l)] ? fc : dc;
      col[static_cast<std::size_t>(l)] = next;
      next += 3;
    }
  }
  FillCost(in, trunk_defect, col);
  int row = FillDynamicsAndContacts(in, col);
  row = FillTrunkOutputs(in, row, trunk_defect);
  FillSwingOutputs(in, row, col);
  FillBounds(in, col);

  const QpResult& r = solver_.Solve(qp_);
  out->status = r.status;
  out->iterations = r.iterations;
  out->com_error = y_c_;
  out->orientation_error = e_;
  if (r.status != QpStatus::kOptimal) {
    out->torque = last_torque_;
    return r.status;
  }
  const auto z = r.z();
  out->acceleration.template head<kNv>() = z.template segment<kNv>(kAcc);
  if constexpr (!kArmInModel) out->acceleration.template tail<22 - kNv>().setZero();
  out->torque = z.template segment<12>(kTorque);
  out->defect_norm = z.tail(kNumVariables - trunk_defect).template lpNorm<Eigen::Infinity>();
  for (int l = 0; l < 4; ++l) {
    const auto L = static_cast<std::size_t>(l);
    out->force[L] = in.stance[L] ? Eigen::Vector3d(z.template segment<3>(col[L])) : Eigen::Vector3d::Zero();
  }
  last_torque_ = out->torque;
  return r.status;
}

template class WholeBodyQp<16>;
template class WholeBodyQp<12>;

}  // namespace locomanip::wbc
