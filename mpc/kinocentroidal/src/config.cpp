#include "locomanip/mpc/kinocentroidal/config.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>

#include "config/loader/config_node.hpp"

namespace locomanip::mpc::kinocentroidal {

namespace {

using config::ConfigNode;
constexpr double kInf = std::numeric_limits<double>::infinity();

template <int n>
Eigen::Matrix<double, n, 1> Numbers(const ConfigNode& parent, const char* key,
                                    const Eigen::Matrix<double, n, 1>& fallback, double lo, double hi) {
  auto node = parent.Optional(key);
  if (!node) return fallback;
  if (!node->IsSequence() || node->yaml().size() != static_cast<std::size_t>(n)) {
    node->Fail("value is not a list of " + std::to_string(n) + " numbers",
               "a list of " + std::to_string(n) + " numbers in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
  }
  Eigen::Matrix<double, n, 1> out;
  const std::vector<ConfigNode> items = node->Items();
  for (int i = 0; i < n; ++i) out(i) = items[i].AsDouble(lo, hi);
  return out;
}

void ReadWeights(const ConfigNode& w, KinoWeights& o) {
  o.cost_scale = w.GetDouble("cost_scale", o.cost_scale, 1e-12, 1e6);
  if (auto b = w.Optional("base")) {
    o.Q_p = Numbers<3>(*b, "Q_p", o.Q_p, 0.0, kInf);
    o.Q_v = Numbers<3>(*b, "Q_v", o.Q_v, 0.0, kInf);
    o.Q_theta = Numbers<3>(*b, "Q_theta", o.Q_theta, 0.0, kInf);
    o.Q_omega = Numbers<3>(*b, "Q_omega", o.Q_omega, 0.0, kInf);
    o.base_terminal_factor = b->GetDouble("terminal_factor", o.base_terminal_factor, 0.0, 1e6);
    o.R_grf = b->GetDouble("R_grf", o.R_grf, 1e-12, kInf);  // > 0: every input penalised
    b->CheckNoUnknownKeys();
  }
  if (auto a = w.Optional("arm")) {
    o.Q_q = Numbers<4>(*a, "Q_q", o.Q_q, 0.0, kInf);
    o.R_qd = Numbers<4>(*a, "R_qd", o.R_qd, 0.0, kInf);
    o.arm_terminal_factor = a->GetDouble("terminal_factor", o.arm_terminal_factor, 0.0, 1e6);
    a->CheckNoUnknownKeys();
  }
  // Every input must be penalised (the objective's Hessian in u positive definite).
  if (!(o.R_qd.minCoeff() > 0.0))
    w.Fail("an arm joint-velocity weight is zero", "arm.R_qd > 0 for every joint");
  w.CheckNoUnknownKeys();
}

KinoConfig Read(const ConfigNode& root) {
  KinoConfig c;
  c.horizon = static_cast<int>(root.GetInt("horizon", c.horizon, 1, 100));
  c.sampling_time = root.GetDouble("sampling_time", c.sampling_time, 1e-4, 1.0);
  if (auto g = root.Optional("gait")) ReadGaitSection(*g, c.gait);
  c.friction_coefficient = root.GetDouble("friction_coefficient", c.friction_coefficient, 0.05, 2.0);
  if (auto f = root.Optional("normal_force"))
    ReadNormalForceSection(*f, c.min_normal_force, c.max_normal_force);
  if (auto f = root.Optional("foothold")) {
    c.foothold_com_shift_gain = f->GetDouble("com_shift_gain", c.foothold_com_shift_gain, 0.0, 2.0);
    ReadFootholdSection(*f, c.foothold);
  }
  if (auto v = root.Optional("velocity_integral")) ReadVelocityIntegralSection(*v, c.velocity_integral);
  if (auto w = root.Optional("weights")) ReadWeights(*w, c.weights);
  if (auto s = root.Optional("ipopt")) ReadIpoptSection(*s, c.ipopt);
  if (auto a = root.Optional("arm_pd")) {
    c.arm_pd.kp = Numbers<4>(*a, "kp", c.arm_pd.kp, 0.0, 1e4);
    c.arm_pd.kd = Numbers<4>(*a, "kd", c.arm_pd.kd, 0.0, 1e3);
    a->CheckNoUnknownKeys();
  }
  root.CheckNoUnknownKeys();
  return c;
}

}  // namespace

KinoConfig LoadKinoConfig(const std::string& path) {
  return Read(ConfigNode::LoadFile(path));
}

KinoConfig ParseKinoConfig(const std::string& yaml_text, const std::string& source_name) {
  return Read(ConfigNode::LoadString(yaml_text, source_name));
}

std::string DefaultKinoConfigPath() {
  if (const char* env = std::getenv("LOCOMANIP_KINOCENTROIDAL_CONFIG"); env != nullptr && *env != '\0')
    return env;
  // The source tree from a build directory; the installed copy on the robot (as DefaultNmpcConfigPath).
  if (std::ifstream(LOCOMANIP_KINOCENTROIDAL_DEFAULT_CONFIG).good())
    return LOCOMANIP_KINOCENTROIDAL_DEFAULT_CONFIG;
  return "/etc/locomanip/kinocentroidal.yaml";
}

}  // namespace locomanip::mpc::kinocentroidal
