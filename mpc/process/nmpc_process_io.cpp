#include "mpc/process/nmpc_process_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace locomanip::mpc {

namespace {
// wbc::EstimatorStatus values kOk, kPredictOnly, kInitialized, kDiverged (wbc::IsUsable) are 0..3.
constexpr bool EstimateUsable(uint32_t status) noexcept {
  return status <= 3;
}
constexpr int64_t Ns(double ms) noexcept {
  return static_cast<int64_t>(ms * 1e6);
}
}  // namespace

double NearestAngle(double q, double near) noexcept {
  return near + std::remainder(q - near, 2.0 * M_PI);
}

NmpcInputs::NmpcInputs(const std::string& stack, runtime::HealthPublisher& health, const Timeouts& timeouts,
                       const NmpcReference& default_reference)
    : health_(health),
      timeouts_(timeouts),
      default_reference_(default_reference),
      estimate_in_(stack, "estimate"),
      arm_in_(stack, "arm.state"),
      reference_in_(stack, "reference"),
      ref_(default_reference) {
  health_.DeclareInput(0, "estimate");
  health_.DeclareInput(1, "arm.state");
  health_.DeclareInput(2, "reference");
}

bool NmpcInputs::Read(int64_t now_ns) noexcept {
  const ipc::Freshness fe = estimate_in_.Check(now_ns, Ns(timeouts_.estimate_ms), &est_);
  const ipc::Freshness fa = arm_in_.Check(now_ns, Ns(timeouts_.arm_ms), &arm_);
  const ipc::Freshness fr = reference_in_.Check(now_ns, Ns(timeouts_.reference_ms), &ref_msg_);
  const auto age = [now_ns](ipc::Freshness f, const ipc::MsgHeader& h) {
    return f == ipc::Freshness::kNoData ? int64_t{-1} : now_ns - h.stamp_ns;
  };
  health_.SetInput(0, fe, age(fe, est_.header));
  health_.SetInput(1, fa, age(fa, arm_.header));
  health_.SetInput(2, fr, age(fr, ref_msg_.header));
  // An arm state whose joints have not all answered yet carries zeros, not angles: never plan from it.
  const bool arm_measured = fa == ipc::Freshness::kFresh && ipc::ArmStateMeasured(arm_);
  if (fe != ipc::Freshness::kFresh || !arm_measured || !EstimateUsable(est_.status) ||
      est_.header.seq == last_estimate_seq_) {
    // Nothing new to plan from: no plan (consumers see its age grow).
    health_.SetCounter(kNoInputCounter, ++no_input_);
    health_.SetStatusText(fe != ipc::Freshness::kFresh   ? "no fresh estimate"
                          : fa != ipc::Freshness::kFresh ? "no fresh arm.state"
                          : !arm_measured                ? "arm.state: not every joint has answered yet"
                                                         : "estimate not usable");
    return false;
  }
  last_estimate_seq_ = est_.header.seq;

  ref_ = default_reference_;
  if (fr == ipc::Freshness::kFresh) {
    ref_.velocity = Vec3(ref_msg_.velocity[0], ref_msg_.velocity[1], 0.0);
    ref_.yaw_rate = ref_msg_.yaw_rate;
    ref_.height = ref_msg_.height;
    ref_.pitch = ref_msg_.pitch;
    for (int j = 0; j < 4; ++j) ref_.arm_q(j) = ref_msg_.arm_q[j];
  }
  yaw_ = have_yaw_ ? NearestAngle(est_.rpy[2], yaw_) : est_.rpy[2];
  have_yaw_ = true;
  return true;
}

FootPositions NmpcInputs::Feet(double foot_radius) const noexcept {
  FootPositions feet{};
  for (int l = 0; l < kNumFeet; ++l) {
    feet[l] = Vec3(est_.foot_position[3 * l], est_.foot_position[3 * l + 1],
                   est_.foot_position[3 * l + 2] - foot_radius);
  }
  return feet;
}

NmpcSolveRecord::NmpcSolveRecord(runtime::HealthPublisher& health) : health_(health) {
  const char* names[] = {"solves",       "invalid_solves", "late_solves",     "iterations_total",
                         "solve_p50_us", "solve_p99_us",   "no_input_cycles", "iterations_max"};
  static_assert(NmpcInputs::kNoInputCounter == 6,
                "NmpcInputs writes the counter declared here as no_input_cycles");
  for (int i = 0; i < 8; ++i) health_.DeclareCounter(i, names[i]);
}

void NmpcSolveRecord::Record(const SolveInfo& info) noexcept {
  ++solves_;
  if (!info.valid) ++invalid_;
  if (info.status == SolveStatus::kLate) ++late_;
  iterations_total_ += static_cast<uint64_t>(std::max(info.iterations, 0));
  iterations_max_ = std::max<uint64_t>(iterations_max_, static_cast<uint64_t>(std::max(info.iterations, 0)));
  solve_stats_.Add(static_cast<float>(info.solve_ms * 1e3));
  health_.SetCounter(0, solves_);
  health_.SetCounter(1, invalid_);
  health_.SetCounter(2, late_);
  health_.SetCounter(3, iterations_total_);
  health_.SetCounter(7, iterations_max_);
  if (solves_ % 6 == 1) {  // ~10 Hz: the window summary sorts up to 1024 samples
    const runtime::CycleStats::Summary s = solve_stats_.Summarise();
    health_.SetCounter(4, static_cast<uint64_t>(s.p50_us));
    health_.SetCounter(5, static_cast<uint64_t>(s.p99_us));
  }
  char text[64];
  std::snprintf(text, sizeof(text), "%s it %d %.1f ms", ToString(info.status), info.iterations,
                info.solve_ms);
  health_.SetStatusText(text);
}

const Solution* WarmStartChain::WarmFor(double time) noexcept {
  last_shift_ = 0;
  if (!have_newest_) return nullptr;
  const long stages = std::lround((time - newest_time_) / sampling_time_);
  // Up to a whole horizon of shifts (then every stage is the repeated tail); older is no warm start.
  if (stages < 1 || stages > horizon_) return nullptr;
  ShiftSolution(newest_, shifted_[0]);
  int in = 0;
  for (long k = 1; k < stages; ++k) {
    ShiftSolution(shifted_[in], shifted_[1 - in]);
    in = 1 - in;
  }
  last_shift_ = static_cast<int>(stages);
  return &shifted_[in];
}

void WarmStartChain::Advance(const Solution& solved, bool valid, double time) noexcept {
  const bool continued = !valid && source_ == WarmStartSource::kNewestIterate && solved.has_duals &&
                         solved.z.allFinite() && solved.lambda.allFinite() && solved.z_L.allFinite() &&
                         solved.z_U.allFinite();
  if (!valid && !continued) return;  // the newest seed stays; WarmFor shifts it by the time that has passed
  newest_ = solved;                  // same dims: no allocation
  newest_.continued_iterate = continued;
  newest_time_ = time;
  have_newest_ = true;
}

void FillPlanHeader(const ipc::BaseEstimate& est, double sampling_time, int horizon, const SolveInfo& info,
                    ipc::NmpcPlan& plan) noexcept {
  plan = ipc::NmpcPlan{};
  plan.state_stamp_ns = est.sample_stamp_ns;
  plan.sampling_time = sampling_time;
  plan.horizon = static_cast<uint32_t>(horizon);
  plan.status = static_cast<uint8_t>(info.status);
  plan.valid = info.valid ? 1 : 0;
  plan.iterations = static_cast<uint16_t>(std::clamp(info.iterations, 0, 65535));
  plan.solve_ms = static_cast<float>(info.solve_ms);
  plan.constraint_violation = static_cast<float>(info.constraint_violation);
  plan.sequence_of_state = static_cast<uint32_t>(est.header.seq);
}

void FillPlanFootholds(const FootPositions& footholds, const std::array<double, kNumFeet>& touchdown,
                       double time, ipc::NmpcPlan& plan) noexcept {
  for (int l = 0; l < kNumFeet; ++l) {
    for (int a = 0; a < 3; ++a) plan.foothold[l][a] = footholds[l](a);
    plan.touchdown_time[l] = touchdown[l] - time;  // +inf: no touchdown (stand)
  }
}

}  // namespace locomanip::mpc
