# The realistic world: the robot as the controllers meet it on hardware. Every figure and its source is in
# config/worlds/README.md; `locomanip run --world realistic`, `locomanip bench terrain --world realistic`.
name: realistic
description: modelled compute latency, noisy delayed sensing, actuator envelope and lag, friction U(0.4, 0.8)
compute:                     # mpc/README.md "Compute latency on the lockstep clock"; fitted by tools/bench/fit_latency.py
  mode: modelled
  machine_class: 2-vCPU AMD EPYC VM with AVX-512, -march=native (the build machine, 2026-12-23)
  cpu_scale: 1.0               # this machine; the paper's i9-12900F would be 13.5 / 8.65 = 1.56 (Ipopt medians)
  # Medians per iteration count, weighted line (d = constant + per_iteration · iterations), 20 s lockstep trots:
  decomposition_riccati: {constant_ms: 0.0313, per_iteration_ms: 0.1334}  # in-stack, 1201 solves, |res| p50 0.017 ms
  decomposition_ipopt: {constant_ms: 3.1553, per_iteration_ms: 2.7405}    # bench nmpc, 600 solves, |res| p50 0.058 ms
  kinocentroidal_ipopt: {constant_ms: 0.7903, per_iteration_ms: 3.9722}   # in-stack, 1201 solves, |res| p50 0.151 ms
  wbc: {constant_ms: 0.038, per_iteration_ms: 0.0}  # cycle p50; not applied (see mpc/README.md)
terrain:
  friction_range: [0.4, 0.8]   # the paper, Sec. IV-A: "μ was varied between 0.4 and 0.8"
# ---- the simulator's side (tools/sim/world/; every key, its ideal default and its source: config/worlds/README.md)
sensors:
  imu:                                   # Bosch BMI088 class (BST-BMI088-DS001, rev. 1.3/1.4), README § IMU
    gyro_noise_density: 2.44e-4          # rad/s/√Hz   = 0.014 °/s/√Hz (datasheet, rate noise density)
    gyro_bias_random_walk: 9.7e-7        # rad/s²/√Hz  = bias stability 2 °/h over a 100 s correlation (derived)
    gyro_bias_initial: 1.75e-3           # rad/s       = 0.1 °/s residual after start-up calibration (our choice;
                                         #               datasheet zero-rate offset ±1 °/s uncalibrated)
    accel_noise_density: 1.72e-3         # m/s²/√Hz    = 175 µg/√Hz (datasheet, output noise density)
    accel_bias_random_walk: 1.0e-4       # m/s³/√Hz    (our choice: no datasheet figure)
    accel_bias_initial: 0.05             # m/s²        ≈ 5 mg (our choice; datasheet zero-g offset ±20 mg)
  leg_encoders:                          # Go2 joint motors (GO-M8010-6 class), README § encoders
    resolution_rad: 3.03e-5              # 2π / (32768 counts per rotor turn · 6.33 gear)
    noise_rad: 0.0                       # a magnetic encoder's noise is below one count at the output
    velocity_noise_rad_s: 0.02           # our choice: the firmware's differentiated, filtered velocity
  arm_encoders:                          # Kinova KA-75+/KA-58: no public figure, README § encoders
    resolution_rad: 3.83e-4              # our choice: a 14-bit absolute output encoder (2π / 16384)
    noise_rad: 0.0
    velocity_noise_rad_s: 0.01
  foot_force:
    noise: 2.0                           # N (the sensor's units are not documented: here N), our choice
  lowstate_link:                         # LowState, robot → driver over wired Ethernet + DDS, README § links
    delay_ms: 0.3
    jitter_ms: 0.4
    loss_probability: 0.001
  arm_link:                              # the arm's feedback frames on its bus
    delay_ms: 0.5
    jitter_ms: 0.5
    loss_probability: 0.001
actuators:
  go2:                                   # README § actuators
    torque_speed_envelope: true          # peak 23.7 / 45.43 N·m, ω_max 30.1 / 15.70 rad/s (description, go2.md §3)
    envelope_knee_fraction: 0.6          # our choice, swept range 0.3–1.0
    torque_time_constant_ms: 2.0         # our choice, swept range 0.5–5
    command_delay_ms: 1.0                # our choice: Ethernet + one 1 kHz motor-bus cycle
  arm:
    armature: [0.02, 0.02, 0.02, 0.005]  # kg·m², J_rotor · N² (derived, no datasheet figure); sweep ×[0.25, 2.5]
    command_delay_ms: 1.0
