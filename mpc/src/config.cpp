#include "locomanip/mpc/config.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>

#include "config/loader/config_node.hpp"

namespace locomanip::mpc {

namespace {

using config::ConfigNode;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A list of n non-negative numbers (each element range-checked so the error names its index).
template <int n>
Eigen::Matrix<double, n, 1> NonNegative(const ConfigNode& parent, const char* key,
                                        const Eigen::Matrix<double, n, 1>& fallback) {
  auto node = parent.Optional(key);
  if (!node) return fallback;
  if (!node->IsSequence() || node->yaml().size() != static_cast<std::size_t>(n)) {
    node->Fail("value is not a list of " + std::to_string(n) + " numbers",
               "a list of " + std::to_string(n) + " non-negative numbers");
  }
  Eigen::Matrix<double, n, 1> out;
  const std::vector<ConfigNode> items = node->Items();
  for (int i = 0; i < n; ++i) out(i) = items[i].AsDouble(0.0, kInf);
  return out;
}

void ReadWeights(const ConfigNode& w, NmpcWeights& out) {
  out.cost_scale = w.GetDouble("cost_scale", out.cost_scale, 1e-12, 1e6);
  if (auto s = w.Optional("srb")) {
    out.Q_p = NonNegative<3>(*s, "Q_p", out.Q_p);
    out.Q_v = NonNegative<3>(*s, "Q_v", out.Q_v);
    out.Q_theta = NonNegative<3>(*s, "Q_theta", out.Q_theta);
    out.Q_omega = NonNegative<3>(*s, "Q_omega", out.Q_omega);
    out.srb_terminal_factor = s->GetDouble("terminal_factor", out.srb_terminal_factor, 0.0, 1e6);
    out.R_grf = s->GetDouble("R_grf", out.R_grf, 0.0, kInf);
    s->CheckNoUnknownKeys();
  }
  if (auto a = w.Optional("arm")) {
    out.Q_q_s = NonNegative<4>(*a, "Q_q_s", out.Q_q_s);
    out.Q_qd_s = NonNegative<4>(*a, "Q_qd_s", out.Q_qd_s);
    out.Q_arm_base = a->GetDouble("Q_base", out.Q_arm_base, 0.0, kInf);
    out.arm_terminal_factor = a->GetDouble("terminal_factor", out.arm_terminal_factor, 0.0, 1e6);
    out.R_arm = a->GetDouble("R_torque", out.R_arm, 0.0, kInf);
    a->CheckNoUnknownKeys();
  }
  if (auto i = w.Optional("interaction")) {
    out.R_int_force = i->GetDouble("R_force", out.R_int_force, 0.0, kInf);
    out.R_int_torque = i->GetDouble("R_torque", out.R_int_torque, 0.0, kInf);
    i->CheckNoUnknownKeys();
  }
  // Every input must be penalised: the Hessian of the objective in u is then positive definite.
  if (out.R_grf <= 0.0 || out.R_arm <= 0.0 || out.R_int_force <= 0.0 || out.R_int_torque <= 0.0) {
    w.Fail("an input weight is zero", "R_grf, R_torque, interaction.R_force and interaction.R_torque > 0");
  }
  w.CheckNoUnknownKeys();
}

void ReadIpopt(const ConfigNode& s, IpoptSettings& o) {
  o.max_iterations = static_cast<int>(s.GetInt("max_iterations", o.max_iterations, 1, 10000));
  o.tolerance = s.GetDouble("tolerance", o.tolerance, 1e-14, 1.0);
  o.constraint_tolerance = s.GetDouble("constraint_tolerance", o.constraint_tolerance, 1e-14, 1.0);
  if (auto m = s.Optional("mu_strategy")) o.mu_strategy = m->AsEnum({"monotone", "adaptive"});
  o.mu_init = s.GetDouble("mu_init", o.mu_init, 1e-12, 1e3);
  o.cold_mu_init = s.GetDouble("cold_mu_init", o.cold_mu_init, 1e-12, 1e3);
  o.warm_start_bound_push = s.GetDouble("warm_start_bound_push", o.warm_start_bound_push, 1e-15, 0.5);
  o.warm_start_mult_bound_push = s.GetDouble("warm_start_mult_bound_push", o.warm_start_mult_bound_push, 1e-15, 0.5);
  o.mumps_mem_percent = static_cast<int>(s.GetInt("mumps_mem_percent", o.mumps_mem_percent, 0, 10000));
  o.mumps_permuting_scaling = static_cast<int>(s.GetInt("mumps_permuting_scaling", o.mumps_permuting_scaling, 0, 7));
  o.mumps_scaling = static_cast<int>(s.GetInt("mumps_scaling", o.mumps_scaling, -2, 77));
  o.mumps_pivot_order = static_cast<int>(s.GetInt("mumps_pivot_order", o.mumps_pivot_order, 0, 7));
  if (auto m = s.Optional("nlp_scaling_method")) o.nlp_scaling_method = m->AsEnum({"none", "gradient-based"});
  o.tune_malloc = s.GetBool("tune_malloc", o.tune_malloc);
  o.warm_start = s.GetBool("warm_start", o.warm_start);
  o.print_level = static_cast<int>(s.GetInt("print_level", o.print_level, 0, 12));
  o.max_constraint_violation = s.GetDouble("max_constraint_violation", o.max_constraint_violation, 1e-14, 1e3);
  o.deadline_ms = s.GetDouble("deadline_ms", o.deadline_ms, 0.0, 1e6);
  o.time_cap_margin_ms = s.GetDouble("time_cap_margin_ms", o.time_cap_margin_ms, 0.0, 1e3);
  // linear_solver is deliberately not configurable: Debian's Ipopt 3.11.9 has MUMPS only, and
  // linear_solver=ma97 makes it call exit(1) (shared/facts/platform.md).
  s.CheckNoUnknownKeys();
}

void ReadRiccati(const ConfigNode& s, RiccatiSettings& o) {
  o.max_iterations = static_cast<int>(s.GetInt("max_iterations", o.max_iterations, 1, 10000));
  o.tolerance = s.GetDouble("tolerance", o.tolerance, 1e-14, 1.0);
  o.constraint_tolerance = s.GetDouble("constraint_tolerance", o.constraint_tolerance, 1e-14, 1.0);
  o.mu_init = s.GetDouble("mu_init", o.mu_init, 1e-12, 1e3);
  o.cold_mu_init = s.GetDouble("cold_mu_init", o.cold_mu_init, 1e-12, 1e3);
  o.warm_start_bound_push = s.GetDouble("warm_start_bound_push", o.warm_start_bound_push, 1e-15, 0.5);
  o.warm_start_mult_bound_push = s.GetDouble("warm_start_mult_bound_push", o.warm_start_mult_bound_push, 1e-15, 0.5);
  o.warm_start = s.GetBool("warm_start", o.warm_start);
  o.max_constraint_violation = s.GetDouble("max_constraint_violation", o.max_constraint_violation, 1e-14, 1e3);
  o.deadline_ms = s.GetDouble("deadline_ms", o.deadline_ms, 0.0, 1e6);
  o.time_cap_margin_ms = s.GetDouble("time_cap_margin_ms", o.time_cap_margin_ms, 0.0, 1e3);
  o.simplified_newton_below = s.GetDouble("simplified_newton_below", o.simplified_newton_below, 0.0, 1.0);
  s.CheckNoUnknownKeys();
}

NmpcConfig Read(const ConfigNode& root) {
  NmpcConfig c;
  c.horizon = static_cast<int>(root.GetInt("horizon", c.horizon, 1, 100));
  c.sampling_time = root.GetDouble("sampling_time", c.sampling_time, 1e-4, 1.0);
  if (auto g = root.Optional("gait")) ReadGaitSection(*g, c.gait);
  c.friction_coefficient = root.GetDouble("friction_coefficient", c.friction_coefficient, 0.05, 2.0);
  if (auto f = root.Optional("normal_force")) ReadNormalForceSection(*f, c.min_normal_force, c.max_normal_force);
  if (auto b = root.Optional("baumgarte")) {
    c.baumgarte_alpha = b->GetDouble("alpha", c.baumgarte_alpha, 0.0, 1e4);
    c.baumgarte_beta = b->GetDouble("beta", c.baumgarte_beta, 0.0, 1e4);
    b->CheckNoUnknownKeys();
  }
  if (auto w = root.Optional("weights")) ReadWeights(*w, c.weights);
  if (auto f = root.Optional("foothold")) {
    // Read before the shared section reader, which then counts the key as known (the kino-centroidal baseline's
    // config reads it the same way).
    c.foothold_com_shift_gain = f->GetDouble("com_shift_gain", c.foothold_com_shift_gain, 0.0, 2.0);
    ReadFootholdSection(*f, c.foothold);
  }
  if (auto v = root.Optional("velocity_integral")) ReadVelocityIntegralSection(*v, c.velocity_integral);
  if (auto s = root.Optional("ipopt")) ReadIpoptSection(*s, c.ipopt);
  if (auto s = root.Optional("solver")) {
    c.solver = s->AsEnum({"ipopt", "riccati"}) == "riccati" ? NmpcSolverType::kRiccati : NmpcSolverType::kIpopt;
  }
  if (auto s = root.Optional("riccati")) ReadRiccati(*s, c.riccati);
  root.CheckNoUnknownKeys();
  return c;
}

}  // namespace

void ReadVelocityIntegralSection(const ConfigNode& n, VelocityIntegralParameters& out) {
  out.gain = n.GetDouble("gain", out.gain, 0.0, 20.0);
  out.limit = n.GetDouble("limit", out.limit, 0.0, 2.0);
  out.command_ratio = n.GetDouble("command_ratio", out.command_ratio, 0.0, 10.0);
  out.standing_limit = n.GetDouble("standing_limit", out.standing_limit, 0.0, 2.0);
  out.leak_time = n.GetDouble("leak_time", out.leak_time, 0.0, 1e4);
  n.CheckNoUnknownKeys();
}

void ReadGaitSection(const ConfigNode& g, GaitParameters& out) {
  if (auto t = g.Optional("type")) {
    out.type = t->AsEnum({"trot", "stand"}) == "trot" ? GaitType::kTrot : GaitType::kStand;
  }
  out.step_time = g.GetDouble("step_time", out.step_time, 0.02, 5.0);
  out.start_time = g.GetDouble("start_time", out.start_time);
  g.CheckNoUnknownKeys();
}

void ReadFootholdSection(const ConfigNode& f, FootholdParameters& out) {
  out.feedback_gain = f.GetDouble("feedback_gain", out.feedback_gain, 0.0, 10.0);
  out.max_offset = f.GetDouble("max_offset", out.max_offset, 0.0, 2.0);
  out.ground_height = f.GetDouble("ground_height", out.ground_height, -10.0, 10.0);
  f.CheckNoUnknownKeys();
}

void ReadIpoptSection(const ConfigNode& s, IpoptSettings& out) { ReadIpopt(s, out); }

void ReadNormalForceSection(const ConfigNode& f, double& min_force, double& max_force) {
  min_force = f.GetDouble("min", min_force, 0.0, 1e4);
  max_force = f.GetDouble("max", max_force, 1.0, 1e5);
  if (max_force <= min_force) f.Fail("max <= min", "normal_force.max > normal_force.min");
  f.CheckNoUnknownKeys();
}

const char* ToString(NmpcSolverType s) noexcept { return s == NmpcSolverType::kRiccati ? "riccati" : "ipopt"; }

StateVector NmpcWeights::StageStateWeights() const {
  StateVector q = StateVector::Constant(Q_arm_base);
  q.segment<3>(xi::kP) = Q_p;
  q.segment<3>(xi::kV) = Q_v;
  q.segment<3>(xi::kTheta) = Q_theta;
  q.segment<3>(xi::kOmega) = Q_omega;
  q.segment<4>(xi::kQs) = Q_q_s;
  q.segment<4>(xi::kQsDot) = Q_qd_s;
  return q;
}

StateVector NmpcWeights::TerminalStateWeights() const {
  StateVector p = StageStateWeights();
  p.head<12>() *= srb_terminal_factor;
  p.tail<20>() *= arm_terminal_factor;
  return p;
}

InputVector NmpcWeights::InputWeights() const {
  InputVector r;
  r.segment<12>(ui::kF).setConstant(R_grf);
  r.segment<4>(ui::kTau).setConstant(R_arm);
  r.segment<3>(ui::kFint).setConstant(R_int_force);
  r.segment<3>(ui::kTauInt).setConstant(R_int_torque);
  return r;
}

NmpcConfig LoadNmpcConfig(const std::string& path) { return Read(ConfigNode::LoadFile(path)); }

NmpcConfig ParseNmpcConfig(const std::string& yaml_text, const std::string& source_name) {
  return Read(ConfigNode::LoadString(yaml_text, source_name));
}

std::string DefaultNmpcConfigPath() {
  if (const char* env = std::getenv("LOCOMANIP_NMPC_CONFIG"); env != nullptr && *env != '\0') return env;
  // The source tree when running from a build directory; the installed copy (cmake --install, the .deb) on
  // the robot, where the source tree is not.
  if (std::ifstream(LOCOMANIP_MPC_DEFAULT_CONFIG).good()) return LOCOMANIP_MPC_DEFAULT_CONFIG;
  return "/etc/locomanip/nmpc.yaml";
}

}  // namespace locomanip::mpc
