// Which robot model the WBC's QP runs on (`locomanip-wbc --wbc-model`, the `wbc_model` variable of
// config/sim.yaml) and, for the locomotion model, where the arm's wrench on the trunk comes from
// (`--arm-wrench`, the `arm_wrench` variable):
//
//   --wbc-model full        the 22-DoF robot, arm included (WholeBodyController; the default, today's WBC).
//                           --arm-wrench is not used (the arm is in the model), only checked for its value.
//   --wbc-model locomotion  the 18-DoF quadruped (LocomotionWholeBodyController) + a wrench at the mount:
//     --arm-wrench plan     the plan's λ_int sampled at the WBC's time (PlanSample::lambda_int: the stage's
//                           zero-order hold, as the arm torques): the decomposition NMPC, which plans it;
//     --arm-wrench gravity  the arm's gravity wrench at the measured arm joints (arm_gravity_wrench.hpp):
//                           the kino-centroidal baseline, whose plan's λ_int is 0;
//     --arm-wrench none     no arm wrench at all: the ablation "locomotion (no arm wrench)".
// The source is explicit, not derived from the NMPC in use: with `plan` a baseline plan would silently give
// the `none` ablation, so `locomanip run --controller kinocentroidal` sets arm_wrench=gravity, and
// locomanip-wbc warns when `plan` meets --arm-pd-config (the baseline's arm PD). While settling (no plan to
// sample, the arm held at the last plan's joints) `plan` uses the gravity wrench.
//
// RT class: parsing and construction at setup (throw std::invalid_argument naming the option); Compute
// noexcept, allocation-free.
#pragma once

#include <optional>
#include <string>

#include "locomanip/model/description.hpp"
#include "wbc/whole_body/arm_gravity_wrench.hpp"
#include "wbc/whole_body/plan_sampler.hpp"
#include "wbc/whole_body/whole_body_controller.hpp"

namespace locomanip::wbc {

enum class WbcModel { kFull, kLocomotion };
enum class ArmWrenchSource { kPlan, kGravity, kNone };

inline constexpr const char* kWbcModelValues = "full, locomotion";
inline constexpr const char* kArmWrenchValues = "plan, gravity, none";

// "--wbc-model: 'x' is not one of full, locomotion" on anything else (and likewise for --arm-wrench).
WbcModel ParseWbcModel(const std::string& value);
ArmWrenchSource ParseArmWrenchSource(const std::string& value);
const char* ToString(WbcModel model) noexcept;
const char* ToString(ArmWrenchSource source) noexcept;

// The QP of the chosen model, and the arm wrench it is given.
class WbcModelQp {
 public:
  // description: the robot as built (the world's arm armature applied); r_TC_T: the SRB CoM, trunk frame.
  WbcModelQp(const model::RobotDescription& description, const Eigen::Vector3d& r_TC_T,
             const WbcConfig& config, WbcModel model, ArmWrenchSource source);

  // Sets in->arm_wrench (locomotion: from `target` if tracking a plan with the plan source, else the gravity
  // wrench at in->q, or 0), then one QP. `settling`: the target is the settle's, not a plan's.
  QpStatus Compute(const PlanSample& target, bool settling, WbcInput* in, WbcOutput* out) noexcept;

  WbcModel model() const noexcept { return model_; }
  ArmWrenchSource arm_wrench() const noexcept { return source_; }
  // The start-up log line: the model and, for the locomotion model, the wrench source.
  std::string Describe() const;

 private:
  WbcModel model_;
  ArmWrenchSource source_;
  std::optional<WholeBodyController> full_;
  std::optional<LocomotionWholeBodyController> locomotion_;
  std::optional<ArmGravityWrench> gravity_;
};

}  // namespace locomanip::wbc
