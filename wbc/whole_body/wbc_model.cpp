#include "wbc/whole_body/wbc_model.hpp"

#include <stdexcept>

#include "locomanip/model/multibody.hpp"
#include "locomanip/model/srb.hpp"

namespace locomanip::wbc {

WbcModel ParseWbcModel(const std::string& value) {
  if (value == "full") return WbcModel::kFull;
  if (value == "locomotion") return WbcModel::kLocomotion;
  throw std::invalid_argument("--wbc-model: '" + value + "' is not one of " + kWbcModelValues);
}

ArmWrenchSource ParseArmWrenchSource(const std::string& value) {
  if (value == "plan") return ArmWrenchSource::kPlan;
  if (value == "gravity") return ArmWrenchSource::kGravity;
  if (value == "none") return ArmWrenchSource::kNone;
  throw std::invalid_argument("--arm-wrench: '" + value + "' is not one of " + kArmWrenchValues);
}

const char* ToString(WbcModel model) noexcept {
  return model == WbcModel::kFull ? "full" : "locomotion";
}

const char* ToString(ArmWrenchSource source) noexcept {
  switch (source) {
    case ArmWrenchSource::kPlan:
      return "plan";
    case ArmWrenchSource::kGravity:
      return "gravity";
    case ArmWrenchSource::kNone:
      return "none";
  }
  return "?";
}

WbcModelQp::WbcModelQp(const model::RobotDescription& description, const Eigen::Vector3d& r_TC_T,
                       const WbcConfig& config, WbcModel model, ArmWrenchSource source)
    : model_(model), source_(source) {
  if (model_ == WbcModel::kFull) {
    full_.emplace(model::BuildRobotModel(description), r_TC_T, config);
    return;
  }
  const model::SrbParameters srb = model::ComputeSrbParameters(description);
  locomotion_.emplace(model::BuildQuadrupedModel(description), r_TC_T, config, srb.p_TBo_T);
  if (source_ != ArmWrenchSource::kNone) gravity_.emplace(description);
}

QpStatus WbcModelQp::Compute(const PlanSample& target, bool settling, WbcInput* in, WbcOutput* out) noexcept {
  if (full_) return full_->Compute(*in, out);
  if (source_ == ArmWrenchSource::kPlan && !settling)
    in->arm_wrench = target.lambda_int;
  else if (source_ == ArmWrenchSource::kNone)
    in->arm_wrench.setZero();
  else
    in->arm_wrench = gravity_->Compute(in->q);
  return locomotion_->Compute(*in, out);
}

std::string WbcModelQp::Describe() const {
  if (model_ == WbcModel::kFull) return "wbc model: full (22 DoF, the arm in the model; --arm-wrench unused)";
  std::string s = "wbc model: locomotion (18 DoF, the quadruped alone), arm wrench at the mount: ";
  switch (source_) {
    case ArmWrenchSource::kPlan:
      return s + "plan (the plan's λ_int; the arm's gravity wrench while settling)";
    case ArmWrenchSource::kGravity:
      return s + "gravity (the arm's weight at the measured arm joints)";
    case ArmWrenchSource::kNone:
      return s + "none (ablation)";
  }
  return s;
}

}  // namespace locomanip::wbc
