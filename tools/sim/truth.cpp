#include "tools/sim/truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace locomanip::sim {

std::pair<double, double> RollPitch(const double* q) noexcept {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
          std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0))};
}

void FillTruth(const Physics& p, const std::array<double, 3>& push_force, double sim_time_s,
               ipc::SimTruth* out) noexcept {
  ipc::SimTruth& t = *out;
  t.sim_time_s = sim_time_s;
  for (int i = 0; i < 3; ++i) {
    t.base_position[i] = p.base_pos()[i];
    t.base_linear_velocity[i] = p.base_linvel()[i];
    t.base_angular_velocity[i] = p.base_angvel()[i];
    t.com_position[i] = p.com()[i];
    t.end_effector_position[i] = p.ee_pos()[i];
    t.external_force[i] = push_force[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 4; ++i) t.base_quat[i] = p.base_quat()[i];
  const mjData* d = p.data();
  for (int i = 0; i < kLegs; ++i) t.leg_q[i] = d->qpos[model::kLegQpos[i]];
  for (int j = 0; j < kArm; ++j) t.arm_q[j] = d->qpos[model::kArmQpos[j]];
  t.foot_contact_bits = p.FootContactBits();
  t.body_ground_contact = p.BodyGroundContact() ? 1u : 0u;
}

TruthPublisher::TruthPublisher(const std::string& stack, const std::string& channel) : writer_(stack, channel) {}

void TruthPublisher::Publish(const Physics& physics, const std::array<double, 3>& push_force,
                             int64_t now_ns) noexcept {
  FillTruth(physics, push_force, static_cast<double>(now_ns) * 1e-9, &msg_);
  writer_.Publish(msg_, now_ns);
}

void RunSummary::Add(const ipc::SimTruth& t) noexcept {
  const double h = t.base_position[2];
  const auto [roll, pitch] = RollPitch(t.base_quat);
  if (!has_) {
    has_ = true;
    first_x_ = t.base_position[0];
    first_t_ = t.sim_time_s;
    h_min_ = h_max_ = h;
  }
  last_x_ = t.base_position[0];
  last_t_ = t.sim_time_s;
  h_min_ = std::min(h_min_, h);
  h_max_ = std::max(h_max_, h);
  max_roll_ = std::max(max_roll_, std::fabs(roll));
  max_pitch_ = std::max(max_pitch_, std::fabs(pitch));
  if (h > criteria_.arm_height_m) height_armed_ = true;
  // A robot that starts lying has its trunk on the ground: like the low-base criterion, body contact counts as a
  // fall only once the trunk has been up (above fall_height_armed_above_m).
  const bool contact = height_armed_ && t.body_ground_contact != 0;
  const bool tilt = std::fabs(roll) > criteria_.roll_pitch_rad || std::fabs(pitch) > criteria_.roll_pitch_rad;
  const bool low = height_armed_ && h < criteria_.height_m;
  body_contact_ |= contact;
  tilt_ |= tilt;
  low_ |= low;
  if (!fell_ && (contact || tilt || low)) {
    fell_ = true;
    fall_time_s_ = t.sim_time_s;
  }
}

std::string RunSummary::ToJson(const std::vector<SummaryField>& extra) const {
  auto num = [](double v) { return record::JsonNumber(v, 9); };
  const double time = sim_time_s();
  std::vector<SummaryField> f = {
      {"sim_time_s", num(last_t_)},
      {"distance_m", num(distance_m())},
      {"fell", fell_},
      {"fall_time_s", fell_ ? num(fall_time_s_) : record::Json(nullptr)},
      {"fell_body_contact", body_contact_},
      {"fell_tilt", tilt_},
      {"fell_low_base", low_},
      {"base_height_min_m", num(h_min_)},
      {"base_height_max_m", num(h_max_)},
      {"max_abs_roll_rad", num(max_roll_)},
      {"max_abs_pitch_rad", num(max_pitch_)},
      {"mean_speed_mps", num(time > 0 ? distance_m() / time : 0.0)},
      {"fall_roll_pitch_rad", num(criteria_.roll_pitch_rad)},
      {"fall_height_m", num(criteria_.height_m)},
      {"fall_height_armed_above_m", num(criteria_.arm_height_m)},
  };
  f.insert(f.end(), extra.begin(), extra.end());
  // One member a line, each value compact, as the file has always looked (and a later key of the same
  // name replaces an earlier one, as a JSON reader would have read the old text).
  record::Json object = record::Json::object();
  for (const auto& [key, value] : f) object[key] = value;
  std::string out = "{";
  bool first = true;
  for (const auto& [key, value] : object.items()) {
    out += (first ? "\n  " : ",\n  ") + record::DumpJson(key) + ": " + record::DumpJson(value);
    first = false;
  }
  return out + "\n}\n";
}

}  // namespace locomanip::sim
