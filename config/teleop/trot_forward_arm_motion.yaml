# Scripted reference for the arm-motion terrain comparison (issue #7; tools/bench/README.md "Arm motion"): the
# trot_forward.yaml walk (stand 3 s, ramp to 0.5 m/s by 5 s, hold until 30 s) with the arm swinging all along, so the
# arm's reaction wrench on the trunk changes throughout the walk -- the situation the decomposition NMPC models (arm
# dynamics and the interaction wrench) and the kino-centroidal baseline does not (arm joint positions only, tracked by
# a joint PD). Poses alternate every 2 s between A = (0.5, 3.0, 5.2, 0) and B = (-0.5, 3.8, 5.6, 0): joint
# speeds 0.5 / 0.4 / 0.2 rad/s (the wrist joint 4 stays: the NMPC weights it 270x less than joint 1, config/nmpc.yaml) under linear interpolation, inside the Kinova's 36 deg/s (0.63 rad/s) and
# 48 deg/s (0.84 rad/s) actuator limits (the joint velocity limits of the Gen2 URDF in Kinovarobotics/kinova-ros,
# noetic-devel, from the data sheet per its commit 8c305788). Format: config/teleop/README.md.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27, arm_q: [0.0, 3.8, 5.6, 0.0]}
  - {t: 3}
  - {t: 5, velocity: [0.5, 0.0], arm_q: [-0.5, 3.8, 5.6, 0.0]}   # arm on its way to B while the walk ramps up
  - {t: 7, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 9, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 11, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 13, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 15, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 17, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 19, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 21, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 23, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 25, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 27, arm_q: [0.5, 3.0, 5.2, 0.0]}
  - {t: 29, arm_q: [-0.5, 3.8, 5.6, 0.0]}
  - {t: 30, arm_q: [0.0, 3.8, 5.6, 0.0]}      # back towards the carry pose
  - {t: 30, velocity: [0.0, 0.0]}             # same time: a step to 0, held from then on
