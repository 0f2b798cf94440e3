// The 500 Hz whole-body controller: the QP of the paper's eq. (12), solved by wbc/qp's DenseQpSolver, on one
// of two robot models (`locomanip-wbc --wbc-model`, wbc/README.md "Two models"), one class template over the
// model's hinge count NJ so that both share every line of the QP:
//   full        WholeBodyQp<16> = WholeBodyController: floating trunk, 12 leg joints, 4 arm joints
//               (model::BuildRobotModel, fingers locked), the arm torques τ_a of the NMPC plan given;
//   locomotion  WholeBodyQp<12> = LocomotionWholeBodyController: the quadruped alone, floating trunk + 12 leg
//               joints (model::BuildQuadrupedModel: no arm body in its mass or inertia), the arm replaced
//               by a known wrench λ it exerts on the trunk at the arm mount Bo (the paper's Section III-C
//               "full-order locomotion model"; where λ comes from: wbc_model.hpp).
//
// Notation (nv = 6 + NJ: 22 or 18; model/multibody.hpp coordinates, which are MuJoCo's qpos/qvel):
//   v̇ ∈ ℝⁿᵛ generalized accelerations, τ ∈ ℝ¹² leg torques, f = (f_ℓ)_{ℓ ∈ stance} ∈ ℝ^{3·n_st} ground
//   forces (world axes, at the foot sphere centres), δ ∈ ℝ^{6 + 3·n_sw} output defects, τ_a ∈ ℝ⁴ the arm
//   torques of the NMPC plan (full model: given, not decided here: Section III-A applies them directly),
//   λ = (f_int, τ_int) ∈ ℝ⁶ (locomotion model: given).
//
//   decision z = (v̇, τ, f, δ),  n = nv + 12 + 12 + 6 (52 or 48) whatever the contact (3·n_st + 3·n_sw = 12)
//
//   minimise   γ1/2 ‖τ‖² + γ2/2 ‖f − f_des‖² + γ3/2 ‖δ‖² + ε/2 ‖v̇‖²                         (12), ε tiny
//   subject to M(q) v̇ + h(q, v) = S_legsᵀ τ + S_armᵀ τ_a + Σ_{ℓ∈st} J_ℓᵀ f_ℓ    dynamics, full (22 rows)
//              M(q) v̇ + h(q, v) = S_legsᵀ τ + J_Boᵀ λ   + Σ_{ℓ∈st} J_ℓᵀ f_ℓ    locomotion (18 rows)
//              J_ℓ v̇ + J̇_ℓ v = 0,  ℓ ∈ stance                                    no slip (3·n_st rows)
//              J_y v̇ + J̇_y v − ÿ_des + K_D ẏ + K_P y = δ                          outputs (6 + 3·n_sw rows)
//              |f_x|, |f_y| ≤ μ f_z  (4 rows per stance foot),  f_z ∈ [f_z,min, f_z,max],  |τ| ≤ τ_max
//
// Full: the arm's reaction on the trunk is in M, h and S_armᵀ τ_a: the arm rows of the dynamics fix its
// accelerations from the given τ_a, and their coupling terms load the trunk exactly as the real arm does.
// Locomotion: λ is the wrench the ARM EXERTS ON THE TRUNK, force f_int and couple τ_int, at the trunk-fixed
// point Bo (r_TBo_T, model::SrbParameters::p_TBo_T), world axes: the NMPC's λ_int (mpc/types.hpp ui::kFint,
// mpc/README.md "Sign conventions"; standing, f_int = M_arm g = (0, 0, −43.2 N)). With v = (ṗ_T (world),
// ω_B (trunk), q̇) its generalized force J_Boᵀ λ is (f_int; r_TBo_T × Rᵀ f_int + Rᵀ τ_int; 0₁₂): only the
// trunk rows.
//
// Outputs y = y_a − y_des (virtual constraints), the same in both models:
//   CoM    y_c = p_T + R r_TC − p_des, the SRB centre of mass as the NMPC defines it (a point of the trunk,
//          model::SrbParameters::p_TC_T), so the WBC tracks the same point the NMPC plans;
//          J_c = [I, −R [r_TC]×, 0], J̇_c v = ω × (ω × R r_TC)
//   trunk  the rotation error e = R_des log(R_desᵀ R) (world), ẏ = ω − ω_des, ÿ = ω̇ − ω̇_des with ω̇ = R ω̇_B:
//          the geometric form of the paper's Euler-angle output, free of the Euler singularity and of yaw
//          wrap
//   swing  y_ℓ = p_ℓ − p_ℓ,des(t) (the foot sphere centre vs. the Bézier of swing_trajectory.hpp)
// K_P, K_D are the paper's 400, 40 by default (per output group in WbcConfig).
//
// RT class: the constructor allocates (setup); Compute is noexcept and allocation-free; status codes, no
// exceptions.
#pragma once

#include <Eigen/Core>
#include <array>

#include "locomanip/model/multibody.hpp"
#include "locomanip/wbc/qp/dense_qp.hpp"
#include "wbc/whole_body/plan_sampler.hpp"

namespace locomanip::wbc {

struct WbcGains {
  double kp = 400.0;  // K_P (1/s²), paper
  double kd = 40.0;   // K_D (1/s), paper
};

struct WbcConfig {
  double gamma_torque = 1.0;   // γ1
  double gamma_force = 1e7;    // γ2
  double gamma_defect = 1e6;   // γ3
  double regularization = 1e-6;  // ε on v̇ (keeps H positive definite on the equality null space in any case)
  WbcGains com;
  WbcGains orientation;
  WbcGains swing;
  double friction = 0.6;       // μ of the pyramid (the NMPC's, config/nmpc.yaml)
  double fz_min = 0.0;         // N: unilateral contact
  double fz_max = 250.0;       // N
  std::array<double, 12> torque_limit{};  // N·m per leg joint (model effort); 0 → from the description
};

// What the controller needs each cycle. q, v: the full-order state from the estimate, the Go2 joints and the
// arm joints (both models read it: the locomotion model its first 19 / 18 entries, trunk and legs, the same
// coordinates in both models since the arm's joints come after the legs'). Desired values: from the NMPC
// plan (plan_sampler.hpp) and the swing curves.
struct WbcInput {
  Eigen::Matrix<double, 23, 1> q = Eigen::Matrix<double, 23, 1>::Zero();
  Eigen::Matrix<double, 22, 1> v = Eigen::Matrix<double, 22, 1>::Zero();
  std::array<bool, 4> stance{true, true, true, true};
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  // p_des (world)
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R_des
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      // ω_des (world)
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  // ω̇_des (world)
  std::array<Eigen::Vector3d, 4> force = ZeroFeet();                 // f_des per foot (world)
  std::array<Eigen::Vector3d, 4> swing_position = ZeroFeet();        // foot sphere centre targets (world), swing feet only
  std::array<Eigen::Vector3d, 4> swing_velocity = ZeroFeet();
  std::array<Eigen::Vector3d, 4> swing_acceleration = ZeroFeet();
  Eigen::Vector4d arm_torque = Eigen::Vector4d::Zero();  // τ_a (full model only)
  // λ = (f_int, τ_int): the wrench the arm exerts on the trunk at Bo, world axes (locomotion model only).
  Eigen::Matrix<double, 6, 1> arm_wrench = Eigen::Matrix<double, 6, 1>::Zero();
};

struct WbcOutput {
  QpStatus status = QpStatus::kInvalidProblem;
  int iterations = 0;
  Eigen::Matrix<double, 12, 1> torque = Eigen::Matrix<double, 12, 1>::Zero();  // τ (leg joints, SDK order)
  std::array<Eigen::Vector3d, 4> force = ZeroFeet();                                      // f (0 for swing feet)
  // v̇ in the full model's coordinates; the locomotion model leaves the arm's 4 entries at 0.
  Eigen::Matrix<double, 22, 1> acceleration = Eigen::Matrix<double, 22, 1>::Zero();
  double defect_norm = 0.0;                 // ‖δ‖∞
  Eigen::Vector3d com_error = Eigen::Vector3d::Zero();          // y_c
  Eigen::Vector3d orientation_error = Eigen::Vector3d::Zero();  // e
};

template <int NJ>
class WholeBodyQp {
 public:
  static_assert(NJ == 16 || NJ == 12, "the full robot (16 hinges) or the quadruped alone (12)");
  static constexpr bool kArmInModel = NJ == 16;  // else the arm acts through the given wrench λ
  static constexpr int kNv = 6 + NJ;
  static constexpr int kNumVariables = kNv + 12 + 12 + 6;
  static constexpr int kNumEqualities = kNv + 12 + 6;
  static constexpr int kNumInequalities = 16;
  using Config = Eigen::Matrix<double, 7 + NJ, 1>;
  using Tangent = Eigen::Matrix<double, kNv, 1>;

  // r_TC_T: the SRB centre of mass in the trunk frame (model::SrbParameters::p_TC_T); r_TBo_T: the arm mount
  // Bo in the trunk frame (model::SrbParameters::p_TBo_T), where λ acts (locomotion model only). Throws
  // std::invalid_argument on a bad config (naming the field) or a model without the foot frames.
  WholeBodyQp(const model::Model<double, NJ>& robot, const Eigen::Vector3d& r_TC_T, const WbcConfig& config,
              const Eigen::Vector3d& r_TBo_T = Eigen::Vector3d::Zero());

  // One QP. On anything but kOptimal the output's torque is the previous optimal one (the caller decides when
  // to give up: wbc_main.cpp). Never throws, never allocates.
  QpStatus Compute(const WbcInput& in, WbcOutput* out) noexcept;

  // The QP's warm start (on by default; off only to measure what it buys: locomanip bench wbc).
  void set_warm_start(bool on) noexcept {
    QpOptions o = solver_.options();
    o.warm_start = on;
    solver_.SetOptions(o);
    if (!on) solver_.ResetWarmStart();
  }
  const WbcConfig& config() const noexcept { return config_; }
  const QpProblem& problem() const noexcept { return qp_; }
  const model::Model<double, NJ>& model() const noexcept { return model_; }
  int foot_frame(int leg) const noexcept { return foot_frames_[static_cast<std::size_t>(leg)]; }

 private:
  // The parts of Compute, in its order; `col` is each foot's first column (stance force or swing defect).
  void FillCost(const WbcInput& in, int trunk_defect, const std::array<int, 4>& col) noexcept;
  // FillDynamicsAndContacts and FillTrunkOutputs return the next free equality row.
  int FillDynamicsAndContacts(const WbcInput& in, const std::array<int, 4>& col) noexcept;
  int FillTrunkOutputs(const WbcInput& in, int row, int trunk_defect) noexcept;
  void FillSwingOutputs(const WbcInput& in, int row, const std::array<int, 4>& col) noexcept;
  void FillBounds(const WbcInput& in, const std::array<int, 4>& col) noexcept;

  model::Model<double, NJ> model_;
  model::Data<double, NJ> data_;
  Eigen::Vector3d r_TC_T_;
  Eigen::Vector3d r_TBo_T_;
  WbcConfig config_;
  std::array<int, 4> foot_frames_{};
  QpProblem qp_;
  DenseQpSolver solver_;
  Config q_ = Config::Zero();  // this cycle's state in the model's coordinates
  Tangent v_ = Tangent::Zero();
  Eigen::Matrix<double, 3, kNv> J_foot_[4];
  Eigen::Vector3d bias_foot_[4];
  Eigen::Vector3d y_c_ = Eigen::Vector3d::Zero();  // this cycle's output errors (FillTrunkOutputs)
  Eigen::Vector3d e_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 12, 1> last_torque_ = Eigen::Matrix<double, 12, 1>::Zero();
};

extern template class WholeBodyQp<16>;
extern template class WholeBodyQp<12>;

// The full-order WBC (22 DoF, the default) and the locomotion-only WBC (18 DoF, the arm as a wrench).
using WholeBodyController = WholeBodyQp<16>;
using LocomotionWholeBodyController = WholeBodyQp<12>;

}  // namespace locomanip::wbc
