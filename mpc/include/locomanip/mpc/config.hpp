// NMPC configuration: horizon, sampling, gait, constraints, the paper's weights (Section IV-A) and the solver
// options, as typed structs with documented defaults (the defaults ARE the shipped config/nmpc.yaml).
//
// RT class: setup only. Errors: LoadNmpcConfig / ParseNmpcConfig throw config::ConfigError naming file, line, key
// path, the offending value and the expectation.
#pragma once

#include <string>

#include "locomanip/mpc/gait.hpp"
#include "locomanip/mpc/solve_time_model.hpp"
#include "locomanip/mpc/types.hpp"
#include "locomanip/mpc/velocity_integral.hpp"

namespace locomanip::config {
class ConfigNode;
}

namespace locomanip::mpc {

// Diagonal quadratic weights of eq. (11): J = s · (Σ_k ‖x_k − x_k^ref‖²_Q + ‖u_k‖²_R + ‖x_N − x_N^ref‖²_P).
struct NmpcWeights {
  // SRB (Q^SRB blocks; P^SRB = srb_terminal_factor · Q^SRB; R^SRB per GRF component).
  Vec3 Q_p{1e8, 1e8, 8e8};
  Vec3 Q_v{1e6, 1e6, 1e6};
  Vec3 Q_theta{1e8, 1e8, 5e8};
  Vec3 Q_omega{5e4, 5e4, 5e4};
  double srb_terminal_factor = 20.0;
  double R_grf = 100.0;
  // Arm (Q^arm on q_s and q̇_s; the base terms p_b, θ_b, ṗ_b, θ̇_b are 0 in the paper).
  Eigen::Vector4d Q_q_s{8.5e7, 8e7, 8e6, 3e5};
  Eigen::Vector4d Q_qd_s{8e5, 8e5, 8e4, 8e5};
  double Q_arm_base = 0.0;
  double arm_terminal_factor = 10.0;
  double R_arm = 100.0;
  // Interaction wrench R^int = blockdiag(R_f 1, R_τ 1).
  double R_int_force = 500.0;
  double R_int_torque = 5.0;
  // Overall scale s of the objective (does not change the minimiser; see README "Scaling").
  double cost_scale = 1e-6;

  StateVector StageStateWeights() const;     // diag Q
  StateVector TerminalStateWeights() const;  // diag P
  InputVector InputWeights() const;          // diag R
};

struct IpoptSettings {
  int max_iterations = 10;             // per cycle (the paper: 10); tests of convergence raise it
  double tolerance = 1e-6;             // Ipopt tol
  double constraint_tolerance = 1e-6;  // Ipopt constr_viol_tol (unscaled)
  std::string mu_strategy = "adaptive";  // measured: 2.2 vs 4.3 warm iterations of monotone (README)
  double mu_init = 1e-3;               // warm-started solves
  double cold_mu_init = 0.1;           // first (cold) solve
  double warm_start_bound_push = 1e-6;
  double warm_start_mult_bound_push = 1e-6;
  int mumps_mem_percent = 10;
  int mumps_permuting_scaling = 0;
  int mumps_scaling = 0;
  int mumps_pivot_order = 6;           // QAMD: measured fastest ordering here (README)
  std::string nlp_scaling_method = "none";
  bool tune_malloc = true;             // mallopt(M_MMAP_THRESHOLD, M_TRIM_THRESHOLD): keep freed heap in the process
  bool warm_start = true;
  int print_level = 0;
  // Validity of a returned iterate.
  double max_constraint_violation = 1e-3;  // above this (unscaled, max-norm) a solution is never valid
  double deadline_ms = 0.0;                // > 0: stop before exceeding it (predicted from the iteration cost)
  // The time cap stops this much before deadline_ms (deadline_predictor.hpp): headroom for the machine's
  // jitter and the cycle's work around the solve. A solve is late (invalid) only past deadline_ms itself.
  double time_cap_margin_ms = 1.0;
  SolveTimeModel time_model;               // enabled: the deadline and solve_ms use the modelled time
};

// The structure-exploiting solver (riccati_solver.hpp): primal-dual interior point, Riccati Newton step.
struct RiccatiSettings {
  int max_iterations = 10;                 // per cycle, as Ipopt's
  double tolerance = 1e-7;                 // scaled KKT error (Ipopt's "tol" definition); 10x tighter than Ipopt's (cheap iterations)
  double constraint_tolerance = 1e-8;      // unscaled max-norm constraint violation for convergence (Ipopt: 1e-6)
  double mu_init = 1e-3;                   // warm-started solves: upper limit of the first barrier parameter
  double cold_mu_init = 0.1;               // cold solve: initial barrier parameter
  double warm_start_bound_push = 1e-6;     // relative push of variables and slacks into the interior (warm)
  double warm_start_mult_bound_push = 1e-6;// smallest inequality multiplier at a warm start
  bool warm_start = true;
  double max_constraint_violation = 1e-3;  // validity bound, as IpoptSettings
  double deadline_ms = 0.0;                // > 0: stop before exceeding it (predicted from the iteration cost)
  // The time cap stops this much before deadline_ms (deadline_predictor.hpp): headroom for the machine's
  // jitter and the cycle's work around the solve. A solve is late (invalid) only past deadline_ms itself.
  double time_cap_margin_ms = 1.0;
  SolveTimeModel time_model;               // enabled: the deadline and solve_ms use the modelled time
  // > 0: an iterate whose KKT error E is below this (and that converges fast: riccati_solver.hpp) takes a
  // simplified Newton step on the previous factorisation instead of a new Hessian and factorisation. 0: off.
  // Off by default: at 1e-4 the exit KKT error of some converged solves is ~30× Ipopt's (mpc/README.md,
  // "Simplified Newton steps"), which the solver-comparison test does not allow.
  double simplified_newton_below = 0.0;
};

enum class NmpcSolverType { kIpopt, kRiccati };
const char* ToString(NmpcSolverType s) noexcept;

struct NmpcConfig {
  int horizon = 8;                   // N
  double sampling_time = 1.0 / 60.0; // Ts
  GaitParameters gait;
  double friction_coefficient = 0.6;  // μ of the friction pyramid
  double min_normal_force = 2.0;      // f_min (N), stance feet
  double max_normal_force = 250.0;    // f_max (N)
  double baumgarte_alpha = 30.0;      // 1/s
  double baumgarte_beta = 30.0;       // 1/s
  NmpcWeights weights;
  FootholdParameters foothold;
  // foothold.com_shift_gain: fraction of the planar offset of the whole-robot CoM (SRB + arm) from the SRB CoM by
  // which the footholds' neutral point moves (NmpcFrontEnd::Prepare; issue #7, the forward creep with the arm
  // extended). 1: footholds centred on the whole-robot CoM; 0: on the SRB CoM (the behaviour before the fix).
  double foothold_com_shift_gain = 1.0;
  // `velocity_integral: {gain, limit, command_ratio, standing_limit, leak_time}` (velocity_integral.hpp).
  VelocityIntegralParameters velocity_integral;
  IpoptSettings ipopt;
  NmpcSolverType solver = NmpcSolverType::kRiccati;  // "solver: ipopt | riccati" (riccati: 100 % valid in the closed-loop tests, mpc/README.md)
  RiccatiSettings riccati;
};

NmpcConfig LoadNmpcConfig(const std::string& path);
NmpcConfig ParseNmpcConfig(const std::string& yaml_text, const std::string& source_name);
// config/nmpc.yaml in the source tree (overridable with LOCOMANIP_NMPC_CONFIG).
std::string DefaultNmpcConfigPath();

// Readers of the sections another NMPC formulation shares with this one (mpc/kinocentroidal: config/
// kinocentroidal.yaml): the same keys, defaults from `out`, the same validation and error messages.
void ReadGaitSection(const config::ConfigNode& node, GaitParameters& out);
void ReadFootholdSection(const config::ConfigNode& node, FootholdParameters& out);
// `normal_force: {min, max}` (N), max > min.
void ReadNormalForceSection(const config::ConfigNode& node, double& min_force, double& max_force);
void ReadIpoptSection(const config::ConfigNode& node, IpoptSettings& out);
void ReadVelocityIntegralSection(const config::ConfigNode& node, VelocityIntegralParameters& out);

}  // namespace locomanip::mpc
