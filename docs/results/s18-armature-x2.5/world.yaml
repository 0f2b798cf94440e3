# Derived from /tmp/snap-aa6fa8b/config/worlds/realistic.yaml by --world-set (tools/common/world_option.hpp); do not edit.
name: realistic+actuators.arm.armature=[0.05,0.05,0.05,0.0125]+actuators.arm.model_armature=[0.02,0.02,0.02,0.005]
description: modelled compute latency, noisy delayed sensing, actuator envelope and lag, friction U(0.4, 0.8)
compute:
  mode: modelled
  machine_class: 2-vCPU AMD EPYC VM with AVX-512, -march=native (the build machine, 2026-12-23)
  cpu_scale: 1.0
  decomposition_riccati: {constant_ms: 0.0313, per_iteration_ms: 0.1334}
  decomposition_ipopt: {constant_ms: 3.1553, per_iteration_ms: 2.7405}
  kinocentroidal_ipopt: {constant_ms: 0.7903, per_iteration_ms: 3.9722}
  wbc: {constant_ms: 0.038, per_iteration_ms: 0.0}
terrain:
  friction_range: [0.4, 0.8]
sensors:
  imu:
    gyro_noise_density: 2.44e-4
    gyro_bias_random_walk: 9.7e-7
    gyro_bias_initial: 1.75e-3
    accel_noise_density: 1.72e-3
    accel_bias_random_walk: 1.0e-4
    accel_bias_initial: 0.05
  leg_encoders:
    resolution_rad: 3.03e-5
    noise_rad: 0.0
    velocity_noise_rad_s: 0.02
  arm_encoders:
    resolution_rad: 3.83e-4
    noise_rad: 0.0
    velocity_noise_rad_s: 0.01
  foot_force:
    noise: 2.0
  lowstate_link:
    delay_ms: 0.3
    jitter_ms: 0.4
    loss_probability: 0.001
  arm_link:
    delay_ms: 0.5
    jitter_ms: 0.5
    loss_probability: 0.001
actuators:
  go2:
    torque_speed_envelope: true
    envelope_knee_fraction: 0.6
    torque_time_constant_ms: 2.0
    command_delay_ms: 1.0
  arm:
    armature: [0.05, 0.05, 0.05, 0.0125]
    command_delay_ms: 1.0
    model_armature: [0.02, 0.02, 0.02, 0.005]
