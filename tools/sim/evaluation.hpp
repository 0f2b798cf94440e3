// Run evaluation: what the stack was asked to do against what the robot really did. The simulator is the only
// process that sees ground truth, so it is the evaluation authority; this records, during the run,
//   - the command: channel "reference" (ipc::Reference: velocity in the heading frame, yaw rate), polled
//     every physics step; never written, or older than `reference_timeout_ns` = a ZERO command (stand in
//     place, as the NMPC does; the same 500 ms default), counted as such;
//   - the achieved motion: trunk velocity from SimTruth rotated into the heading frame (yaw of the trunk),
//     yaw rate = the world-z component of the trunk's angular velocity;
//   - the planner: channel "nmpc.plan" (ipc::NmpcPlan), every new header.seq → solve_ms, valid, status,
//     iterations (a seq jump of more than one counts the plans missed between two polls). The solve time per
//     iteration is the machine's speed as the solver met it: on the wall clock a slower host shows there
//     first, and a time-capped solver then stops after fewer iterations (the iteration counts);
//   - the arm: the reference's arm joint targets (arm_q of a fresh reference) against the simulator's arm
//     joints, in the series (the paper's Fig. 5: arm joint tracking);
//   - an unmodelled cart, when the scene has one (WatchCart): its world position in the series and its
//     displacement in the summary, so a pushing / pulling trial can be judged by where the cart went;
//   - a time series at `sample_period_ns` (50 Hz) of simulated time, written to CSV at exit
//     (SeriesColumns()).
// Tracking error per physics step while the (fresh) command is nonzero: e = cmd − achieved per component,
// mean |e| and RMS e for vx, vy, yaw rate, and |e| of the planar velocity vector.
//
// RT class: construction and the exit-time functions (WriteSeriesCsv, SummaryFields) are setup; Step / Record
// are noexcept, allocation-free and never wait (the channel reads are lock-free seqlock copies): storage for
// the series and the solve times is reserved at construction for the expected run length, rows beyond it are
// dropped and counted, the statistics stay exact.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "tools/sim/summary_field.hpp"

namespace locomanip::sim {

struct EvaluationConfig {
  int64_t sample_period_ns = 20'000'000;     // series rate: 50 Hz of simulated time
  int64_t reference_timeout_ns = 500'000'000;  // older reference = zero command (locomanip-nmpc's default)
  double expected_duration_s = 0;            // for preallocation; 0 = unknown → default_capacity_s
  double default_capacity_s = 3600;
  double max_plan_rate_hz = 200;             // solve-time samples reserved per second of run
};

// The trunk motion in the heading frame (yaw only), from ground truth.
struct HeadingMotion {
  double vx, vy;     // m/s, heading frame (x forward, y left)
  double yaw_rate;   // rad/s, world z
  double roll, pitch, yaw;  // ZYX, rad
};
HeadingMotion HeadingFrameMotion(const ipc::SimTruth& truth) noexcept;

// The command of one instant (already zero when absent or stale).
struct Command {
  double vx = 0, vy = 0, yaw_rate = 0;
  bool fresh = false;
  // Arm joint targets of the fresh reference; NaN without one (no target: the series shows a gap, not a guess).
  static constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
  std::array<double, ipc::kArmJoints> arm_q = {kNoValue, kNoValue, kNoValue, kNoValue};
};

// One row of series.csv.
struct SeriesRow {
  double t;
  double cmd_vx, cmd_vy, cmd_yaw_rate;
  double cmd_fresh;  // 1 fresh reference, 0 absent or stale (zero command)
  double vx, vy, yaw_rate;
  double x, y, z, roll, pitch, yaw;
  double nmpc_plans;           // so far
  double nmpc_valid_fraction;  // so far (NaN before the first plan)
  double nmpc_solve_ms;        // of the latest plan (NaN before the first)
  // Appended after the original columns (their order is kept for existing readers):
  double arm_q_ref[ipc::kArmJoints];  // reference arm joint targets (NaN: no fresh reference)
  double arm_q[ipc::kArmJoints];      // the simulator's arm joint positions
  double cart_x, cart_y;              // the cart body's world position (NaN: no cart in the scene)
};
// Column names of series.csv, in SeriesRow order.
const std::vector<std::string>& SeriesColumns();

class RunEvaluation {
 public:
  // Opens the readers of "reference" and "nmpc.plan" of `stack` (creating the segments if no writer exists yet).
  // An empty stack: no channels (tests feed Record directly).
  RunEvaluation(const std::string& stack, const EvaluationConfig& config);

  // Every physics step, with the truth just published: polls both channels and calls Record. `clock_now_ns` is on
  // the writers' clock (simulated time on the lockstep clock, CLOCK_MONOTONIC on the wall clock) and decides
  // freshness; truth.sim_time_s places the sample.
  void Step(const ipc::SimTruth& truth, int64_t clock_now_ns) noexcept;

  // The core of Step: one step's command (zero if not fresh), truth, and a plan if a new one was seen (nullptr
  // otherwise; `missed` = plans published since the previous one that were never seen).
  void Record(const ipc::SimTruth& truth, const Command& command, const ipc::NmpcPlan* new_plan,
              uint64_t missed) noexcept;

  // The state estimator's error against the truth (issue: drift per metre walked, velocity RMS): each new
  // "estimate" message is matched with the truth of the instant its Go2 sample was taken (the nearest of the
  // last 32 truths to the estimate's sample_stamp_ns, within 1.5 ms: lockstep runs only). Drift = horizontal position error minus the
  // error at the first matched estimate (the filter's origin is arbitrary), per metre of true horizontal path.
  void RecordEstimate(const ipc::BaseEstimate& estimate) noexcept;

  // Set-up: the world position of the cart body (a row of mjData::xpos, updated by every physics step before Step
  // is called), valid for the evaluation's lifetime; nullptr (the default) = no cart. Read in Step, never written.
  void WatchCart(const double* cart_position_world) noexcept { cart_position_ = cart_position_world; }

  // Exit time: writes the series (header line + rows). False with *error set if the file cannot be written.
  bool WriteSeriesCsv(const std::string& path, std::string* error) const;
  // Exit time: the summary's keys (name, JSON value text), in order. Sorts the stored solve times.
  std::vector<SummaryField> SummaryFields();

  std::size_t rows() const noexcept { return rows_.size(); }
  uint64_t rows_dropped() const noexcept { return rows_dropped_; }
  const std::vector<SeriesRow>& series() const noexcept { return rows_; }
  uint64_t plans() const noexcept { return plans_; }
  double command_active_s() const noexcept { return active_s_; }
  // Mean |e| over the active time, NaN if the command was never nonzero: vx, vy, yaw rate, planar |v|.
  std::array<double, 4> mean_abs_error() const noexcept;
  std::array<double, 4> rms_error() const noexcept;
  // Nearest-rank percentile of the solve times seen (q in [0, 1]); NaN without plans. Sorts them (exit time).
  double SolvePercentileMs(double q);
  // The same of solve_ms / iterations over the plans that took at least one iteration.
  double PerIterationPercentileMs(double q);

 private:
  EvaluationConfig config_;
  std::unique_ptr<ipc::LatestReader<ipc::Reference>> reference_in_;
  std::unique_ptr<ipc::LatestReader<ipc::NmpcPlan>> plan_in_;
  std::unique_ptr<ipc::LatestReader<ipc::BaseEstimate>> estimate_in_;
  ipc::BaseEstimate estimate_msg_{};
  uint64_t last_estimate_seq_ = 0;
  // Estimator error.
  std::array<ipc::SimTruth, 32> truth_ring_{};
  std::size_t truth_next_ = 0;
  uint64_t estimates_matched_ = 0, estimates_unmatched_ = 0;
  bool has_offset_ = false;
  double offset_x_ = 0, offset_y_ = 0, drift_x_ = 0, drift_y_ = 0, drift_max_ = 0, path_m_ = 0;
  double last_true_x_ = 0, last_true_y_ = 0, v_err_sq_sum_ = 0;
  // Cart (WatchCart).
  const double* cart_position_ = nullptr;
  bool cart_seen_ = false;
  double cart_x0_ = 0, cart_y0_ = 0, cart_x_ = 0, cart_y_ = 0, cart_max_fwd_ = 0, cart_max_back_ = 0;
  ipc::Reference ref_msg_{};
  ipc::NmpcPlan plan_msg_{};
  uint64_t last_plan_seq_ = 0;

  // Command statistics.
  uint64_t reference_messages_ = 0, last_reference_seq_ = 0;
  double fresh_s_ = 0, active_s_ = 0, last_t_ = 0;
  bool has_t_ = false;
  std::array<double, 4> sum_abs_{}, sum_sq_{};
  // Planner statistics.
  uint64_t plans_ = 0, valid_ = 0, missed_ = 0, samples_dropped_ = 0;
  double solve_sum_ms_ = 0, solve_max_ms_ = 0, last_solve_ms_ = 0;
  std::array<uint64_t, 16> status_counts_{};  // mpc::SolveStatus codes; 15 = any code ≥ 15
  std::array<uint64_t, 33> iteration_counts_{};  // plans by iterations taken; 32 = any count ≥ 32
  std::vector<float> solve_ms_, per_iteration_ms_;
  bool sorted_ = false, per_iteration_sorted_ = false;
  // Series.
  std::vector<SeriesRow> rows_;
  uint64_t rows_dropped_ = 0;
  int64_t next_sample_ns_ = 0;
};

}  // namespace locomanip::sim
