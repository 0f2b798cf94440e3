// Ground truth and the end-of-run summary. For evaluation only: no controller may read either.
//
// TruthPublisher writes ipc::SimTruth on the latest-value channel "sim.truth" every step (stamp = simulated time,
// ns): base pose and twist, whole-robot CoM, end-effector position, joint positions, foot contacts, body-ground
// contact and the push being applied.
//
// RunSummary accumulates the run statistics each step and writes a flat JSON object at exit (`--summary-json FILE`
// or `--out-dir DIR` → DIR/sim_summary.json, which `locomanip run` merges into its own summary). A run "fell" when
//   - the trunk, an arm link or the payload touched the ground or terrain, or
//   - |roll| or |pitch| exceeded fall_roll_pitch_rad, or
//   - the base height dropped below fall_height_m after the base had once been above arm_height_m (so a run that
//     starts lying down is not a fall before it stood up).
// The bounds are options and are written into the JSON.
//
// RT class: construction setup; Publish and Add noexcept and allocation-free; WriteJson is exit-time code.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "ipc/latest_channel.hpp"
#include "ipc/messages/robot.hpp"
#include "tools/sim/physics.hpp"
#include "tools/sim/summary_field.hpp"

namespace locomanip::sim {

class TruthPublisher {
 public:
  TruthPublisher(const std::string& stack, const std::string& channel = "sim.truth");
  void Publish(const Physics& physics, const std::array<double, 3>& push_force, int64_t now_ns) noexcept;
  const ipc::SimTruth& last() const noexcept { return msg_; }

 private:
  ipc::LatestWriter<ipc::SimTruth> writer_;
  ipc::SimTruth msg_{};
};

// Fills a SimTruth from the physics state (shared by the publisher and tests).
void FillTruth(const Physics& physics, const std::array<double, 3>& push_force, double sim_time_s,
               ipc::SimTruth* out) noexcept;

struct FallCriteria {
  double roll_pitch_rad = 0.8;
  double height_m = 0.12;
  double arm_height_m = 0.2;
};

class RunSummary {
 public:
  explicit RunSummary(const FallCriteria& criteria = {}) : criteria_(criteria) {}
  // One step's truth.
  void Add(const ipc::SimTruth& truth) noexcept;

  bool fell() const noexcept { return fell_; }
  double fall_time_s() const noexcept { return fall_time_s_; }
  double distance_m() const noexcept { return has_ ? last_x_ - first_x_ : 0.0; }
  double sim_time_s() const noexcept { return has_ ? last_t_ - first_t_ : 0.0; }

  // A flat JSON object (one member a line): the statistics, the fall bounds, and `extra` (name, value)
  // pairs, in order.
  std::string ToJson(const std::vector<SummaryField>& extra) const;

 private:
  FallCriteria criteria_;
  bool has_ = false;
  double first_x_ = 0, last_x_ = 0, first_t_ = 0, last_t_ = 0;
  double h_min_ = 0, h_max_ = 0, max_roll_ = 0, max_pitch_ = 0;
  bool height_armed_ = false;
  bool fell_ = false, body_contact_ = false, tilt_ = false, low_ = false;
  double fall_time_s_ = -1;
};

// Roll and pitch (ZYX convention) of a w, x, y, z quaternion.
std::pair<double, double> RollPitch(const double* quat) noexcept;

}  // namespace locomanip::sim
