#include "tools/sim/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace locomanip::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The summary's numbers: 9 significant digits, as sim_summary.json has always had them.
record::Json Num(double v) {
  return record::JsonNumber(v, 9);
}

std::size_t Capacity(double seconds, double per_second) {
  return static_cast<std::size_t>(std::ceil(std::max(seconds, 0.0) * per_second)) + 16;
}

}  // namespace

HeadingMotion HeadingFrameMotion(const ipc::SimTruth& t) noexcept {
  const double w = t.base_quat[0], x = t.base_quat[1], y = t.base_quat[2], z = t.base_quat[3];
  HeadingMotion m{};
  m.roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  m.pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  m.yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  const double c = std::cos(m.yaw), s = std::sin(m.yaw);
  const double* v = t.base_linear_velocity;  // world
  m.vx = c * v[0] + s * v[1];
  m.vy = -s * v[0] + c * v[1];
  // World z of R · ω_body: the third row of the rotation matrix.
  const double* wb = t.base_angular_velocity;
  m.yaw_rate = 2 * (x * z - w * y) * wb[0] + 2 * (y * z + w * x) * wb[1] + (1 - 2 * (x * x + y * y)) * wb[2];
  return m;
}

const std::vector<std::string>& SeriesColumns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = {"t",          "cmd_vx",
                                  "cmd_vy",     "cmd_yaw_rate",
                                  "cmd_fresh",  "vx",
                                  "vy",         "yaw_rate",
                                  "x",          "y",
                                  "z",          "roll",
                                  "pitch",      "yaw",
                                  "nmpc_plans", "nmpc_valid_fraction",
                                  "nmpc_solve_ms"};
    for (int j = 0; j < ipc::kArmJoints; ++j) c.push_back("arm_q_ref_" + std::to_string(j));
    for (int j = 0; j < ipc::kArmJoints; ++j) c.push_back("arm_q_" + std::to_string(j));
    c.push_back("cart_x");
    c.push_back("cart_y");
    return c;
  }();
  return columns;
}
// WriteSeriesCsv walks a row as an array of doubles, in SeriesColumns() order.
static_assert(sizeof(SeriesRow) == (17 + 2 * ipc::kArmJoints + 2) * sizeof(double));

RunEvaluation::RunEvaluation(const std::string& stack, const EvaluationConfig& config) : config_(config) {
  if (!stack.empty()) {
    reference_in_ = std::make_unique<ipc::LatestReader<ipc::Reference>>(stack, "reference");
    plan_in_ = std::make_unique<ipc::LatestReader<ipc::NmpcPlan>>(stack, "nmpc.plan");
    estimate_in_ = std::make_unique<ipc::LatestReader<ipc::BaseEstimate>>(stack, "estimate");
  }
  const double seconds = config_.expected_duration_s > 0 ? config_.expected_duration_s : config_.default_capacity_s;
  rows_.reserve(Capacity(seconds, 1e9 / static_cast<double>(config_.sample_period_ns)));
  solve_ms_.reserve(Capacity(seconds, config_.max_plan_rate_hz));
  per_iteration_ms_.reserve(solve_ms_.capacity());
}

void RunEvaluation::Step(const ipc::SimTruth& truth, int64_t clock_now_ns) noexcept {
  Command cmd;
  if (reference_in_) {
    const ipc::Freshness f = reference_in_->Check(clock_now_ns, config_.reference_timeout_ns, &ref_msg_);
    if (f != ipc::Freshness::kNoData && ref_msg_.header.seq != last_reference_seq_) {
      last_reference_seq_ = ref_msg_.header.seq;
      ++reference_messages_;
    }
    if (f == ipc::Freshness::kFresh) {
      cmd.vx = ref_msg_.velocity[0];
      cmd.vy = ref_msg_.velocity[1];
      cmd.yaw_rate = ref_msg_.yaw_rate;
      cmd.fresh = true;
      for (int j = 0; j < ipc::kArmJoints; ++j) cmd.arm_q[static_cast<std::size_t>(j)] = ref_msg_.arm_q[j];
    }
  }
  const ipc::NmpcPlan* plan = nullptr;
  uint64_t missed = 0;
  // published() is one atomic load: the 9 kB plan is copied only when a new one is there.
  if (plan_in_ && plan_in_->published() != last_plan_seq_ && plan_in_->Read(&plan_msg_) &&
      plan_msg_.header.seq != last_plan_seq_) {
    missed = plan_msg_.header.seq > last_plan_seq_ + 1 ? plan_msg_.header.seq - last_plan_seq_ - 1 : 0;
    last_plan_seq_ = plan_msg_.header.seq;
    plan = &plan_msg_;
  }
  truth_ring_[truth_next_++ % truth_ring_.size()] = truth;
  if (estimate_in_ && estimate_in_->published() != last_estimate_seq_ && estimate_in_->Read(&estimate_msg_) &&
      estimate_msg_.header.seq != last_estimate_seq_) {
    last_estimate_seq_ = estimate_msg_.header.seq;
    RecordEstimate(estimate_msg_);
  }
  Record(truth, cmd, plan, missed);
}

// (estimator error)
void RunEvaluation::RecordEstimate(const ipc::BaseEstimate& est) noexcept {
  // Nearest kept truth within 1.5 ms (one physics step plus rounding): on the lockstep clock the Go2 sample's
  // stamp is the simulated time it was published at; on the wall clock stamps are monotonic time, nothing
  // matches and the estimator keys are null.
  const ipc::SimTruth* match = nullptr;
  int64_t best = 1'500'000;
  for (const ipc::SimTruth& t : truth_ring_) {
    const int64_t d = std::llabs(std::llround(t.sim_time_s * 1e9) - est.sample_stamp_ns);
    if (t.sim_time_s > 0 && d <= best) {
      best = d;
      match = &t;
    }
  }
  if (!match) {
    ++estimates_unmatched_;
    return;
  }
  const double tx = match->base_position[0], ty = match->base_position[1];
  const double ex = est.position[0] - tx, ey = est.position[1] - ty;
  if (!has_offset_) {
    has_offset_ = true;
    offset_x_ = ex;
    offset_y_ = ey;
  } else {
    path_m_ += std::hypot(tx - last_true_x_, ty - last_true_y_);
  }
  last_true_x_ = tx;
  last_true_y_ = ty;
  drift_x_ = ex - offset_x_;
  drift_y_ = ey - offset_y_;
  drift_max_ = std::max(drift_max_, std::hypot(drift_x_, drift_y_));
  double sq = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = est.linear_velocity[a] - match->base_linear_velocity[a];
    sq += d * d;
  }
  v_err_sq_sum_ += sq;
  ++estimates_matched_;
}

void RunEvaluation::Record(const ipc::SimTruth& truth, const Command& cmd, const ipc::NmpcPlan* plan,
                           uint64_t missed) noexcept {
  const double t = truth.sim_time_s;
  const double dt = has_t_ ? std::max(0.0, t - last_t_) : 0.0;
  has_t_ = true;
  last_t_ = t;
  const HeadingMotion m = HeadingFrameMotion(truth);

  if (cmd.fresh) fresh_s_ += dt;
  double cart_x = kNaN, cart_y = kNaN;
  if (cart_position_) {
    cart_x = cart_position_[0];
    cart_y = cart_position_[1];
    if (!cart_seen_) {
      cart_seen_ = true;
      cart_x0_ = cart_x;
      cart_y0_ = cart_y;
    }
    cart_x_ = cart_x;
    cart_y_ = cart_y;
    cart_max_fwd_ = std::max(cart_max_fwd_, cart_x - cart_x0_);
    cart_max_back_ = std::max(cart_max_back_, cart_x0_ - cart_x);
  }
  if (cmd.vx != 0 || cmd.vy != 0 || cmd.yaw_rate != 0) {
    active_s_ += dt;
    const double ex = cmd.vx - m.vx, ey = cmd.vy - m.vy, ew = cmd.yaw_rate - m.yaw_rate;
    const std::array<double, 4> e = {ex, ey, ew, std::hypot(ex, ey)};
    for (std::size_t i = 0; i < 4; ++i) {
      sum_abs_[i] += std::fabs(e[i]) * dt;
      sum_sq_[i] += e[i] * e[i] * dt;
    }
  }

  if (plan) {
    ++plans_;
    missed_ += missed;
    if (plan->valid) ++valid_;
    ++status_counts_[std::min<std::size_t>(plan->status, status_counts_.size() - 1)];
    const double ms = plan->solve_ms;
    last_solve_ms_ = ms;
    solve_sum_ms_ += ms;
    solve_max_ms_ = plans_ == 1 ? ms : std::max(solve_max_ms_, ms);
    ++iteration_counts_[std::min<std::size_t>(plan->iterations, iteration_counts_.size() - 1)];
    if (solve_ms_.size() < solve_ms_.capacity()) {
      solve_ms_.push_back(plan->solve_ms);  // within the reserved capacity: no allocation
      sorted_ = false;
      if (plan->iterations > 0) {  // same capacity as solve_ms_: no allocation either
        per_iteration_ms_.push_back(plan->solve_ms / static_cast<float>(plan->iterations));
        per_iteration_sorted_ = false;
      }
    } else {
      ++samples_dropped_;
    }
  }

  const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
  if (t_ns >= next_sample_ns_) {
    while (next_sample_ns_ <= t_ns) next_sample_ns_ += config_.sample_period_ns;
    if (rows_.size() < rows_.capacity()) {
      const double* p = truth.base_position;
      SeriesRow row{t, cmd.vx, cmd.vy, cmd.yaw_rate, cmd.fresh ? 1.0 : 0.0, m.vx, m.vy, m.yaw_rate, p[0],
                    p[1], p[2], m.roll, m.pitch, m.yaw, static_cast<double>(plans_),
                    plans_ ? static_cast<double>(valid_) / static_cast<double>(plans_) : kNaN,
                    plans_ ? last_solve_ms_ : kNaN, {}, {}, cart_x, cart_y};
      for (std::size_t j = 0; j < static_cast<std::size_t>(ipc::kArmJoints); ++j) {
        row.arm_q_ref[j] = cmd.arm_q[j];
        row.arm_q[j] = truth.arm_q[j];
      }
      rows_.push_back(row);
    } else {
      ++rows_dropped_;
    }
  }
}

std::array<double, 4> RunEvaluation::mean_abs_error() const noexcept {
  std::array<double, 4> out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = active_s_ > 0 ? sum_abs_[i] / active_s_ : kNaN;
  return out;
}

std::array<double, 4> RunEvaluation::rms_error() const noexcept {
  std::array<double, 4> out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = active_s_ > 0 ? std::sqrt(sum_sq_[i] / active_s_) : kNaN;
  return out;
}

namespace {

// Nearest rank: the smallest value with at least q·n values at or below it; NaN when empty. Sorts once.
double NearestRank(std::vector<float>& values, bool& sorted, double q) {
  if (values.empty()) return kNaN;
  if (!sorted) {
    std::sort(values.begin(), values.end());
    sorted = true;
  }
  const double n = static_cast<double>(values.size());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(std::clamp(q, 0.0, 1.0) * n - 1e-9)));
  return values[std::min(rank, values.size()) - 1];
}

// "key:count,…" of the nonzero entries.
template <std::size_t N>
std::string Counts(const std::array<uint64_t, N>& counts) {
  std::string out;
  for (std::size_t k = 0; k < N; ++k)
    if (counts[k] != 0) out += (out.empty() ? "" : ",") + std::to_string(k) + ":" + std::to_string(counts[k]);
  return out;
}

}  // namespace

double RunEvaluation::SolvePercentileMs(double q) {
  return NearestRank(solve_ms_, sorted_, q);
}

double RunEvaluation::PerIterationPercentileMs(double q) {
  return NearestRank(per_iteration_ms_, per_iteration_sorted_, q);
}

bool RunEvaluation::WriteSeriesCsv(const std::string& path, std::string* error) const {
  std::ofstream out(path);
  if (!out) {
    *error = "cannot open " + path + " for writing";
    return false;
  }
  const auto& columns = SeriesColumns();
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  char buf[32];
  for (const SeriesRow& r : rows_) {
    const double* v = &r.t;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (std::isfinite(v[i]))
        std::snprintf(buf, sizeof(buf), "%.9g", v[i]);
      else
        std::snprintf(buf, sizeof(buf), "nan");
      out << (i ? "," : "") << buf;
    }
    out << "\n";
  }
  if (!out.flush()) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

std::vector<SummaryField> RunEvaluation::SummaryFields() {
  const record::Json null = nullptr;
  const std::array<double, 4> mean = mean_abs_error(), rms = rms_error();
  const std::string status = Counts(status_counts_);
  const char* reference = reference_messages_ == 0 ? "absent" : fresh_s_ > 0 ? "received" : "stale";
  return {
      {"reference", reference},
      {"reference_messages", record::Json(reference_messages_)},
      {"reference_fresh_s", Num(fresh_s_)},
      {"reference_absent_or_stale_s", Num(std::max(0.0, last_t_ - fresh_s_))},
      {"command_active_s", Num(active_s_)},
      {"track_vx_err_mean_mps", Num(mean[0])},
      {"track_vx_err_rms_mps", Num(rms[0])},
      {"track_vy_err_mean_mps", Num(mean[1])},
      {"track_vy_err_rms_mps", Num(rms[1])},
      {"track_yaw_rate_err_mean_radps", Num(mean[2])},
      {"track_yaw_rate_err_rms_radps", Num(rms[2])},
      {"track_v_err_mean_mps", Num(mean[3])},
      {"track_v_err_rms_mps", Num(rms[3])},
      {"nmpc_plans", record::Json(plans_)},
      {"nmpc_plans_missed", record::Json(missed_)},
      {"nmpc_valid_fraction", plans_ ? Num(static_cast<double>(valid_) / static_cast<double>(plans_)) : null},
      {"nmpc_invalid_plans", record::Json(plans_ - valid_)},
      {"nmpc_status_counts", status},
      {"nmpc_solve_ms_p50", Num(SolvePercentileMs(0.50))},
      {"nmpc_solve_ms_p99", Num(SolvePercentileMs(0.99))},
      {"nmpc_solve_ms_max", plans_ ? Num(solve_max_ms_) : null},
      {"nmpc_solve_ms_mean", plans_ ? Num(solve_sum_ms_ / static_cast<double>(plans_)) : null},
      {"nmpc_solve_samples_dropped", record::Json(samples_dropped_)},
      {"nmpc_iteration_counts", Counts(iteration_counts_)},
      {"nmpc_ms_per_iteration_p50", Num(PerIterationPercentileMs(0.50))},
      {"estimator_samples", record::Json(estimates_matched_)},
      {"estimator_samples_unmatched", record::Json(estimates_unmatched_)},
      {"estimator_path_m", Num(path_m_)},
      {"estimator_drift_xy_m", estimates_matched_ ? Num(std::hypot(drift_x_, drift_y_)) : null},
      {"estimator_drift_xy_max_m", estimates_matched_ ? Num(drift_max_) : null},
      {"estimator_drift_per_m", path_m_ > 0.5 ? Num(std::hypot(drift_x_, drift_y_) / path_m_) : null},
      {"estimator_velocity_rms_mps",
       estimates_matched_ ? Num(std::sqrt(v_err_sq_sum_ / static_cast<double>(estimates_matched_))) : null},
      {"cart_present", cart_seen_},
      {"cart_initial_x_m", cart_seen_ ? Num(cart_x0_) : null},
      {"cart_final_x_m", cart_seen_ ? Num(cart_x_) : null},
      {"cart_displacement_x_m", cart_seen_ ? Num(cart_x_ - cart_x0_) : null},
      {"cart_displacement_y_m", cart_seen_ ? Num(cart_y_ - cart_y0_) : null},
      {"cart_max_forward_m", cart_seen_ ? Num(cart_max_fwd_) : null},
      {"cart_max_backward_m", cart_seen_ ? Num(cart_max_back_) : null},
      {"series_rows", record::Json(rows_.size())},
      {"series_rows_dropped", record::Json(rows_dropped_)},
  };
}

}  // namespace locomanip::sim
