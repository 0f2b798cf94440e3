# The decomposition NMPC (mpc/README.md; Sambhus et al., arXiv:2507.22042, Sections III-A and IV-A).
# Every key is optional; a missing key keeps the default of mpc/include/locomanip/mpc/config.hpp, which equals
# the value written here. Unknown keys are errors.
horizon: 8                      # N (the paper: 8)
sampling_time: 0.016666666667   # Ts (s): 60 Hz
gait:
  type: trot                    # trot | stand
  step_time: 0.2                # s per diagonal pair (the paper: 200 ms)
  start_time: 0.0
friction_coefficient: 0.6       # μ of the friction pyramid (the paper varies it in 0.4–0.8)
normal_force: {min: 2.0, max: 250.0}   # [f_min, f_max] of a stance foot (N)
baumgarte: {alpha: 30.0, beta: 30.0}   # φ̈ + 2α φ̇ + β² φ = 0 (1/s); α = β = 0.5/Ts gives discrete poles at 0.5
weights:
  cost_scale: 1.0e-6            # overall objective scale s (the minimiser does not change; README "Scaling")
  srb:
    Q_p: [1.0e8, 1.0e8, 8.0e8]
    Q_v: [1.0e6, 1.0e6, 1.0e6]
    Q_theta: [1.0e8, 1.0e8, 5.0e8]
    Q_omega: [5.0e4, 5.0e4, 5.0e4]
    terminal_factor: 20         # P_srb = 20 Q_srb
    R_grf: 100                  # R_srb = 100 per GRF component
  arm:
    Q_q_s: [8.5e7, 8.0e7, 8.0e6, 3.0e5]
    Q_qd_s: [8.0e5, 8.0e5, 8.0e4, 8.0e5]
    Q_base: 0                   # p_b, θ_b, ṗ_b, θ̇_b: regulated through the SRB
    terminal_factor: 10         # P_arm = 10 Q_arm
    R_torque: 100               # R_arm
  interaction:
    R_force: 500                # R_int = blockdiag(500 1, 5 1)
    R_torque: 5
foothold:                       # Raibert heuristic (mpc/gait.hpp)
  feedback_gain: 0.17
  max_offset: 0.15
  ground_height: 0.0
  com_shift_gain: 1.0           # neutral point moved by this × the planar offset of the whole-robot CoM (SRB + arm)
                                # from the SRB CoM, in [0, 2]; 0 = about the SRB CoM (forward creep, issue #7)
velocity_integral:              # integral action on the commanded velocity (mpc/velocity_integral.hpp): the command
  gain: 1.0                     # becomes v_cmd + b, db/dt = gain (v_cmd - v_measured) - b / leak_time (1/s; 0 = off)
  limit: 0.25                   # anti-windup clamp |b| <= min(limit, standing_limit + command_ratio |v_cmd|) (m/s):
  command_ratio: 1.0            #   no lurch when a blocked pull is released; at a zero command only enough to stop
  standing_limit: 0.03          #   a slow creep
  leak_time: 0.0                # s; 0 = no leak
solver: riccati                 # riccati (structure-exploiting IPM, mpc/riccati_solver.hpp) | ipopt (reference)
ipopt:                          # measured choices: mpc/README.md "Solver options"
  max_iterations: 10
  tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  mu_strategy: adaptive        # measured better than monotone here (README)
  mu_init: 1.0e-3
  cold_mu_init: 0.1
  warm_start_bound_push: 1.0e-6
  warm_start_mult_bound_push: 1.0e-6
  mumps_mem_percent: 10
  mumps_permuting_scaling: 0
  mumps_scaling: 0
  mumps_pivot_order: 6          # QAMD
  nlp_scaling_method: none
  tune_malloc: true
  warm_start: true
  print_level: 0
  max_constraint_violation: 1.0e-3
  deadline_ms: 0                # 0: no time cap inside the solver
riccati:                        # the Riccati interior-point solver (mpc/README.md "Riccati solver")
  max_iterations: 10
  tolerance: 1.0e-7             # Ipopt's scaled KKT error definition; 10x tighter than ipopt.tolerance
  constraint_tolerance: 1.0e-8
  mu_init: 1.0e-3               # warm-started solves: upper limit of the barrier parameter
  cold_mu_init: 0.1
  warm_start_bound_push: 1.0e-6
  warm_start_mult_bound_push: 1.0e-6
  warm_start: true
  max_constraint_violation: 1.0e-3
  deadline_ms: 0                # 0: no time cap inside the solver
  simplified_newton_below: 0    # > 0: KKT error below which a fast-converging iterate reuses the last factorisation (chord step; riccati_solver.hpp); 0: off
