#include "tools/sim/world/world_summary.hpp"

namespace locomanip::sim::world {
namespace {

using record::Json;

// Every parameter exactly (a double as nlohmann writes it: the shortest text that reads back the same).
Json Link(const config::LinkSpec& l) {
  Json j = {{"delay_ms", l.delay_ms}, {"jitter_ms", l.jitter_ms}, {"loss_probability", l.loss_probability}};
  // The outage only when there is one: the summaries of every other world stay as they were.
  if (l.has_outage()) j["outage_s"] = {l.outage_from_s, l.outage_to_s};
  return j;
}

Json Encoder(const config::EncoderSpec& e) {
  return {{"resolution_rad", e.resolution_rad},
          {"noise_rad", e.noise_rad},
          {"velocity_noise_rad_s", e.velocity_noise_rad_s}};
}

Json Counters(const LinkCounters* c) {
  if (!c) return nullptr;
  Json j = {{"offered", c->offered}, {"lost", c->lost}, {"overflows", c->overflows}};
  if (c->cut > 0) j["cut"] = c->cut;
  return j;
}

Json Imu(const config::ImuSpec& imu) {
  return {{"gyro_noise_density", imu.gyro_noise_density},
          {"gyro_bias_random_walk", imu.gyro_bias_random_walk},
          {"gyro_bias_initial", imu.gyro_bias_initial},
          {"accel_noise_density", imu.accel_noise_density},
          {"accel_bias_random_walk", imu.accel_bias_random_walk},
          {"accel_bias_initial", imu.accel_bias_initial}};
}

Json Actuators(const config::WorldSpec& w, const WorldOutcome& o) {
  const config::Go2ActuatorSpec& g = w.actuators.go2;
  Json arm = {{"armature_configured", w.actuators.arm.armature.has_value()}, {"armature", o.arm_armature}};
  if (const auto& m = w.actuators.arm.model_armature)  // the controllers' model differs from the arm as built
    arm["model_armature"] = *m;
  arm["command_delay_ms"] = w.actuators.arm.command_delay_ms;
  return {{"go2",
           {{"torque_speed_envelope", g.torque_speed_envelope},
            {"envelope_knee_fraction", g.envelope_knee_fraction},
            {"torque_time_constant_ms", g.torque_time_constant_ms},
            {"command_delay_ms", g.command_delay_ms}}},
          {"arm", arm}};
}

Json Terrain(const config::WorldSpec& w, const WorldOutcome& o) {
  Json t = Json::object();
  t["friction_range"] = w.terrain.friction_range ? Json(*w.terrain.friction_range) : Json(nullptr);
  if (o.frictions) {
    t["ground_friction"] = o.frictions->ground;
    t["block_frictions"] = o.frictions->blocks;
  } else {
    t["ground_friction"] = o.scenario_friction;
    t["block_frictions"] = nullptr;
  }
  return t;
}

}  // namespace

Json WorldJson(const config::WorldSpec& w, const WorldOutcome& o) {
  Json j = {{"name", w.name}, {"source", w.source}, {"ideal", w.ideal()}};
  j["sensors"] = {{"imu", Imu(w.sensors.imu)},
                  {"leg_encoders", Encoder(w.sensors.leg_encoders)},
                  {"arm_encoders", Encoder(w.sensors.arm_encoders)},
                  {"foot_force_noise", w.sensors.foot_force_noise},
                  {"lowstate_link", Link(w.sensors.lowstate_link)},
                  {"arm_link", Link(w.sensors.arm_link)}};
  j["actuators"] = Actuators(w, o);
  j["terrain"] = Terrain(w, o);
  j["counters"] = {{"lowstate_link", Counters(o.lowstate_link)},
                   {"arm_link", Counters(o.arm_link)},
                   {"leg_command_delay_overflows", o.leg_command_delay_overflows}};
  return j;
}

}  // namespace locomanip::sim::world
