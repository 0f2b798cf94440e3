// Configuration of the kino-centroidal baseline NMPC (config/kinocentroidal.yaml): horizon, sampling, gait,
// contact constraints and foothold planner as config/nmpc.yaml (the same sections, read by the same
// functions), the weights of the same cost structure mapped onto this formulation's state and input, the
// Ipopt settings (mpc::IpoptSettings, same keys) and the arm joint PD that tracks the planned arm trajectory
// in the WBC.
//
// RT class: setup only. Errors: config::ConfigError naming file, line, key path, value and expectation.
#pragma once

#include <string>

#include "locomanip/mpc/config.hpp"
#include "locomanip/mpc/gait.hpp"
#include "locomanip/mpc/kinocentroidal/model.hpp"

namespace locomanip::mpc::kinocentroidal {

// J = s·(Σ_k ‖x_k − x_k^ref‖²_Q + ‖u_k − u_k^ref‖²_R + ‖x_N − x_N^ref‖²_P), diagonal.
struct KinoWeights {
  Vec3 Q_p{1e8, 1e8, 8e8};      // trunk origin (its reference: the SRB CoM reference moved by −R p_TC)
  Vec3 Q_v{1e6, 1e6, 1e6};      // CoM velocity v_G
  Vec3 Q_theta{1e8, 1e8, 5e8};  // ZYX Euler angles
  Vec3 Q_omega{5e4, 5e4, 5e4};  // angular velocity weight, applied to k̄ = k_G/M as Q_ω (M / I_G,ii)² (README)
  double base_terminal_factor = 20.0;
  Vec4 Q_q{8.5e7, 8e7, 8e6, 3e5};  // arm joint angles
  Vec4 R_qd{8e5, 8e5, 8e4, 8e5};   // arm joint velocities (inputs here; the decomposition's Q_qd_s)
  double arm_terminal_factor = 10.0;
  double R_grf = 100.0;
  double cost_scale = 1e-6;
};

// Joint PD of the WBC around the planned arm state (wbc/whole_body/wbc_main.cpp --arm-pd-config): τ = K_P
// (q_plan − q) + K_D (q̇_plan − q̇), per joint (N·m/rad, N·m·s/rad).
struct ArmPdGains {
  Vec4 kp{100.0, 100.0, 100.0, 20.0};
  Vec4 kd{29.0, 29.0, 29.0, 9.0};
};

struct KinoConfig {
  int horizon = 8;
  double sampling_time = 1.0 / 60.0;
  GaitParameters gait;
  double friction_coefficient = 0.6;
  double min_normal_force = 2.0;
  double max_normal_force = 250.0;
  FootholdParameters foothold;
  // foothold.com_shift_gain: as the decomposition NMPC's (mpc::NmpcConfig): the footholds' neutral point moves by
  // this × the planar offset of the whole-robot CoM from the SRB CoM (1: centred on the whole-robot CoM).
  double foothold_com_shift_gain = 1.0;
  VelocityIntegralParameters velocity_integral;  // the decomposition NMPC's section, same reader and defaults
  KinoWeights weights;
  IpoptSettings ipopt;
  ArmPdGains arm_pd;
};

KinoConfig LoadKinoConfig(const std::string& path);
KinoConfig ParseKinoConfig(const std::string& yaml_text, const std::string& source_name);
// config/kinocentroidal.yaml of the source tree (overridable with LOCOMANIP_KINOCENTROIDAL_CONFIG).
std::string DefaultKinoConfigPath();

}  // namespace locomanip::mpc::kinocentroidal
