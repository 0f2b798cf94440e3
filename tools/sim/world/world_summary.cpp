#include "tools/sim/world/world_summary.hpp"

#include <cstdio>

namespace locomanip::sim::world {
namespace {

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}
std::string Str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}
std::string Link(const config::LinkSpec& l) {
  // The outage only when there is one: the summaries of every other world stay as they were.
  const std::string outage =
      l.has_outage() ? ",\"outage_s\":[" + Num(l.outage_from_s) + "," + Num(l.outage_to_s) + "]" : "";
  return "{\"delay_ms\":" + Num(l.delay_ms) + ",\"jitter_ms\":" + Num(l.jitter_ms) +
         ",\"loss_probability\":" + Num(l.loss_probability) + outage + "}";
}
std::string Encoder(const config::EncoderSpec& e) {
  return "{\"resolution_rad\":" + Num(e.resolution_rad) + ",\"noise_rad\":" + Num(e.noise_rad) +
         ",\"velocity_noise_rad_s\":" + Num(e.velocity_noise_rad_s) + "}";
}
std::string Counters(const LinkCounters* c) {
  if (!c) return "null";
  const std::string cut = c->cut > 0 ? ",\"cut\":" + std::to_string(c->cut) : "";
  return "{\"offered\":" + std::to_string(c->offered) + ",\"lost\":" + std::to_string(c->lost) +
         ",\"overflows\":" + std::to_string(c->overflows) + cut + "}";
}

}  // namespace

std::string WorldJson(const config::WorldSpec& w, const WorldOutcome& o) {
  const config::ImuSpec& imu = w.sensors.imu;
  std::string j = "{\"name\":" + Str(w.name) + ",\"source\":" + Str(w.source) +
                  ",\"ideal\":" + (w.ideal() ? "true" : "false");
  j += ",\"sensors\":{\"imu\":{\"gyro_noise_density\":" + Num(imu.gyro_noise_density) +
       ",\"gyro_bias_random_walk\":" + Num(imu.gyro_bias_random_walk) +
       ",\"gyro_bias_initial\":" + Num(imu.gyro_bias_initial) +
       ",\"accel_noise_density\":" + Num(imu.accel_noise_density) +
       ",\"accel_bias_random_walk\":" + Num(imu.accel_bias_random_walk) +
       ",\"accel_bias_initial\":" + Num(imu.accel_bias_initial) + "}";
  j += ",\"leg_encoders\":" + Encoder(w.sensors.leg_encoders) +
       ",\"arm_encoders\":" + Encoder(w.sensors.arm_encoders);
  j += ",\"foot_force_noise\":" + Num(w.sensors.foot_force_noise);
  j += ",\"lowstate_link\":" + Link(w.sensors.lowstate_link) + ",\"arm_link\":" + Link(w.sensors.arm_link) +
       "}";
  const config::Go2ActuatorSpec& g = w.actuators.go2;
  j += ",\"actuators\":{\"go2\":{\"torque_speed_envelope\":" +
       std::string(g.torque_speed_envelope ? "true" : "false") +
       ",\"envelope_knee_fraction\":" + Num(g.envelope_knee_fraction) +
       ",\"torque_time_constant_ms\":" + Num(g.torque_time_constant_ms) +
       ",\"command_delay_ms\":" + Num(g.command_delay_ms) + "}";
  j += ",\"arm\":{\"armature_configured\":" + std::string(w.actuators.arm.armature ? "true" : "false") +
       ",\"armature\":[" + Num(o.arm_armature[0]) + "," + Num(o.arm_armature[1]) + "," +
       Num(o.arm_armature[2]) + "," + Num(o.arm_armature[3]) + "]";
  if (const auto& m = w.actuators.arm.model_armature)  // the controllers' model differs from the arm as built
    j += ",\"model_armature\":[" + Num((*m)[0]) + "," + Num((*m)[1]) + "," + Num((*m)[2]) + "," +
         Num((*m)[3]) + "]";
  j += ",\"command_delay_ms\":" + Num(w.actuators.arm.command_delay_ms) + "}}";
  j += ",\"terrain\":{\"friction_range\":";
  j += w.terrain.friction_range
           ? "[" + Num((*w.terrain.friction_range)[0]) + "," + Num((*w.terrain.friction_range)[1]) + "]"
           : std::string("null");
  if (o.frictions) {
    j += ",\"ground_friction\":" + Num(o.frictions->ground) + ",\"block_frictions\":[";
    for (std::size_t i = 0; i < o.frictions->blocks.size(); ++i)
      j += (i ? "," : "") + Num(o.frictions->blocks[i]);
    j += "]";
  } else {
    j += ",\"ground_friction\":" + Num(o.scenario_friction) + ",\"block_frictions\":null";
  }
  j += "},\"counters\":{\"lowstate_link\":" + Counters(o.lowstate_link) +
       ",\"arm_link\":" + Counters(o.arm_link) +
       ",\"leg_command_delay_overflows\":" + std::to_string(o.leg_command_delay_overflows) + "}}";
  return j;
}

}  // namespace locomanip::sim::world
