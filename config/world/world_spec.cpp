#include "config/world/world_spec.hpp"

#include <cstdio>

#include "config/loader/config_node.hpp"

namespace locomanip::config {
namespace {

LatencyModel ReadLatencyModel(const ConfigNode& n) {
  LatencyModel m;
  m.constant_ms = n.Required("constant_ms").AsDouble(0.0, 1e4);
  m.per_iteration_ms = n.Required("per_iteration_ms").AsDouble(0.0, 1e4);
  n.CheckNoUnknownKeys();
  return m;
}

ComputeSpec ReadCompute(const ConfigNode& n) {
  ComputeSpec c;
  const std::string mode = n.Required("mode").AsEnum({"none", "modelled", "measured"});
  c.mode = mode == "none"       ? LatencyMode::kNone
           : mode == "modelled" ? LatencyMode::kModelled
                                : LatencyMode::kMeasured;
  c.machine_class = n.GetString("machine_class", "");
  c.cpu_scale = n.GetDouble("cpu_scale", 1.0, 1e-3, 1e3);
  c.deadline_one_period = n.GetBool("deadline_one_period", true);
  auto model = [&](const char* key, LatencyModel& out) {
    if (auto m = n.Optional(key)) {
      out = ReadLatencyModel(*m);
    } else if (c.mode == LatencyMode::kModelled) {
      n.Required(key);  // throws: a modelled world needs every model
    }
  };
  model("decomposition_riccati", c.decomposition_riccati);
  model("decomposition_ipopt", c.decomposition_ipopt);
  model("kinocentroidal_ipopt", c.kinocentroidal_ipopt);
  model("wbc", c.wbc);
  n.CheckNoUnknownKeys();
  return c;
}

ImuSpec ReadImu(const ConfigNode& n) {
  ImuSpec s;
  s.gyro_noise_density = n.GetDouble("gyro_noise_density", 0.0, 0.0, 1.0);
  s.gyro_bias_random_walk = n.GetDouble("gyro_bias_random_walk", 0.0, 0.0, 1.0);
  s.gyro_bias_initial = n.GetDouble("gyro_bias_initial", 0.0, 0.0, 1.0);
  s.accel_noise_density = n.GetDouble("accel_noise_density", 0.0, 0.0, 10.0);
  s.accel_bias_random_walk = n.GetDouble("accel_bias_random_walk", 0.0, 0.0, 10.0);
  s.accel_bias_initial = n.GetDouble("accel_bias_initial", 0.0, 0.0, 10.0);
  n.Allow({"source"});  // citation text
  n.CheckNoUnknownKeys();
  return s;
}

EncoderSpec ReadEncoder(const ConfigNode& n) {
  EncoderSpec s;
  s.resolution_rad = n.GetDouble("resolution_rad", 0.0, 0.0, 0.1);
  s.noise_rad = n.GetDouble("noise_rad", 0.0, 0.0, 0.1);
  s.velocity_noise_rad_s = n.GetDouble("velocity_noise_rad_s", 0.0, 0.0, 10.0);
  n.Allow({"source"});
  n.CheckNoUnknownKeys();
  return s;
}

LinkSpec ReadLink(const ConfigNode& n) {
  LinkSpec s;
  s.delay_ms = n.GetDouble("delay_ms", 0.0, 0.0, 100.0);
  s.jitter_ms = n.GetDouble("jitter_ms", 0.0, 0.0, 100.0);
  s.loss_probability = n.GetDouble("loss_probability", 0.0, 0.0, 0.5);
  if (const auto o = n.Optional("outage_s")) {
    const std::vector<double> span = o->AsDoubleVector(2);
    if (span[0] < 0 || span[1] <= span[0])
      o->Fail("an empty or negative span", "[from, to] seconds of simulated time with 0 <= from < to");
    s.outage_from_s = span[0];
    s.outage_to_s = span[1];
  }
  n.Allow({"source"});
  n.CheckNoUnknownKeys();
  return s;
}

SensorSpec ReadSensors(const ConfigNode& n) {
  SensorSpec s;
  if (auto c = n.Optional("imu")) s.imu = ReadImu(*c);
  if (auto c = n.Optional("leg_encoders")) s.leg_encoders = ReadEncoder(*c);
  if (auto c = n.Optional("arm_encoders")) s.arm_encoders = ReadEncoder(*c);
  if (auto c = n.Optional("foot_force")) {
    s.foot_force_noise = c->GetDouble("noise", 0.0, 0.0, 1e4);
    c->Allow({"source"});
    c->CheckNoUnknownKeys();
  }
  if (auto c = n.Optional("lowstate_link")) s.lowstate_link = ReadLink(*c);
  if (auto c = n.Optional("arm_link")) s.arm_link = ReadLink(*c);
  n.CheckNoUnknownKeys();
  return s;
}

ActuatorSpec ReadActuators(const ConfigNode& n) {
  ActuatorSpec a;
  if (auto g = n.Optional("go2")) {
    a.go2.torque_speed_envelope = g->GetBool("torque_speed_envelope", false);
    a.go2.envelope_knee_fraction = g->GetDouble("envelope_knee_fraction", 1.0, 0.0, 1.0);
    a.go2.torque_time_constant_ms = g->GetDouble("torque_time_constant_ms", 0.0, 0.0, 100.0);
    a.go2.command_delay_ms = g->GetDouble("command_delay_ms", 0.0, 0.0, 100.0);
    g->Allow({"source"});
    g->CheckNoUnknownKeys();
  }
  if (auto k = n.Optional("arm")) {
    for (const char* key : {"armature", "model_armature"}) {
      auto arm = k->Optional(key);
      if (!arm) continue;
      const std::vector<double> v = arm->AsDoubleVector(4);
      for (double x : v) {
        if (!(x >= 0.0 && x <= 100.0))
          arm->Fail("an armature is outside [0, 100] kg·m²", "4 values in [0, 100]");
      }
      (std::string(key) == "armature" ? a.arm.armature : a.arm.model_armature) =
          std::array<double, 4>{v[0], v[1], v[2], v[3]};
    }
    a.arm.command_delay_ms = k->GetDouble("command_delay_ms", 0.0, 0.0, 100.0);
    k->Allow({"source"});
    k->CheckNoUnknownKeys();
  }
  n.CheckNoUnknownKeys();
  return a;
}

TerrainWorldSpec ReadTerrain(const ConfigNode& n) {
  TerrainWorldSpec t;
  if (auto f = n.Optional("friction_range")) {
    const std::vector<double> v = f->AsDoubleVector(2);
    if (!(v[0] > 0.0 && v[0] <= v[1] && v[1] <= 5.0))
      f->Fail("not an interval of friction coefficients", "[lo, hi] with 0 < lo ≤ hi ≤ 5");
    t.friction_range = std::array<double, 2>{v[0], v[1]};
  }
  n.Allow({"source"});
  n.CheckNoUnknownKeys();
  return t;
}

WorldSpec ReadWorld(const ConfigNode& root) {
  WorldSpec w;
  w.source = root.file();
  w.name = root.Required("name").AsString();
  root.Allow({"description"});
  if (auto c = root.Optional("compute")) w.compute = ReadCompute(*c);
  if (auto c = root.Optional("sensors")) w.sensors = ReadSensors(*c);
  if (auto c = root.Optional("actuators")) w.actuators = ReadActuators(*c);
  if (auto c = root.Optional("terrain")) w.terrain = ReadTerrain(*c);
  root.CheckNoUnknownKeys();
  return w;
}

}  // namespace

bool WorldSpec::ideal() const noexcept {
  return !compute.enabled() && !sensors.imu.enabled() && !sensors.leg_encoders.enabled() &&
         !sensors.arm_encoders.enabled() && sensors.foot_force_noise == 0.0 &&
         !sensors.lowstate_link.enabled() && !sensors.arm_link.enabled() && !actuators.go2.enabled() &&
         !actuators.arm.armature && !actuators.arm.model_armature && actuators.arm.command_delay_ms == 0.0 &&
         !terrain.friction_range;
}

WorldSpec LoadWorld(const std::string& path) {
  return ReadWorld(ConfigNode::LoadFile(path));
}

WorldSpec ParseWorld(const std::string& yaml_text, const std::string& source_name) {
  return ReadWorld(ConfigNode::LoadString(yaml_text, source_name));
}

std::string WorldPath(const std::string& name_or_path, const std::string& config_dir) {
  if (name_or_path == "ideal" || name_or_path == "realistic")
    return config_dir + "/worlds/" + name_or_path + ".yaml";
  return name_or_path;
}

const char* ToString(LatencyMode mode) noexcept {
  switch (mode) {
    case LatencyMode::kNone:
      return "none";
    case LatencyMode::kModelled:
      return "modelled";
    case LatencyMode::kMeasured:
      return "measured";
  }
  return "?";
}

}  // namespace locomanip::config
