# The kino-centroidal baseline NMPC (mpc/kinocentroidal/README.md; Sleiman et al., RA-L 2021, as the paper's
# Section IV-D uses it). Every key is optional (defaults: mpc/kinocentroidal/include/.../config.hpp, equal to the
# values here); unknown keys are errors. Horizon, sampling, gait, friction, force bounds and the foothold planner
# are those of config/nmpc.yaml (the WBC reads its gait from there; a test checks the two files agree).
horizon: 8
sampling_time: 0.016666666667
gait:
  type: trot
  step_time: 0.2
  start_time: 0.0
friction_coefficient: 0.6
normal_force: {min: 2.0, max: 250.0}
foothold:
  feedback_gain: 0.17
  max_offset: 0.15
  ground_height: 0.0
  com_shift_gain: 1.0           # as config/nmpc.yaml: footholds about the whole-robot CoM
velocity_integral: {gain: 1.0, limit: 0.25, command_ratio: 1.0, standing_limit: 0.03, leak_time: 0.0}   # as config/nmpc.yaml (mpc/velocity_integral.hpp)
weights:                        # config/nmpc.yaml's, mapped onto this state (README "Cost")
  cost_scale: 1.0e-6
  base:
    Q_p: [1.0e8, 1.0e8, 8.0e8]        # trunk origin vs. the SRB CoM reference moved by −R p_TC
    Q_v: [1.0e6, 1.0e6, 1.0e6]        # CoM velocity v_G = l/M
    Q_theta: [1.0e8, 1.0e8, 5.0e8]
    Q_omega: [5.0e4, 5.0e4, 5.0e4]    # on k̄ = k_G/M as Q_ω (M/I_G,ii)²
    terminal_factor: 20
    R_grf: 100
  arm:
    Q_q: [8.5e7, 8.0e7, 8.0e6, 3.0e5]
    R_qd: [8.0e5, 8.0e5, 8.0e4, 8.0e5]  # joint velocities are inputs here (nmpc.yaml's Q_qd_s)
    terminal_factor: 10
ipopt:                          # as config/nmpc.yaml "ipopt"
  max_iterations: 10
  tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  mu_strategy: adaptive
  mu_init: 1.0e-3
  cold_mu_init: 0.1
  warm_start_bound_push: 1.0e-6
  warm_start_mult_bound_push: 1.0e-6
  mumps_mem_percent: 10
  mumps_permuting_scaling: 0
  mumps_scaling: 0
  mumps_pivot_order: 6
  nlp_scaling_method: none
  tune_malloc: true
  warm_start: true
  print_level: 0
  max_constraint_violation: 1.0e-3
  deadline_ms: 0
arm_pd:                         # the WBC's joint PD around the planned arm state (README "Arm PD")
  kp: [100.0, 100.0, 100.0, 20.0]
  kd: [29.0, 29.0, 29.0, 9.0]
