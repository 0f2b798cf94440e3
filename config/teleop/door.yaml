# Scripted door opening (scenario config/scenarios/door.yaml; suite config/robustness/door.yaml). Format:
# config/teleop/README.md. Trot gait throughout. Reach the handle with (0, 1.8, 4.4, 0) (end effector 0.64 m ahead,
# z ≈ 0.41 m), grasp it (a connect: the hand may turn as the leaf swings), walk ~0.35 m forward pushing the leaf past
# its latch (≈ 0.47 rad at the 0.72 m handle radius), release, arm back to carry, side-step 0.3 m left into the
# doorway and walk 1.8 m through, the body pushing the leaf open.
#
# No operator correction: the −0.13 m/s every velocity command carried while the arm was out (t = 5 … 19)
# compensated the decomposition stack's forward creep with the arm extended (0.11–0.16 m/s), gone since its
# footholds are centred on the whole-robot CoM (issue #7, config/nmpc.yaml foothold.com_shift_gain): the
# velocities below are the net ones the script wants.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27, arm_q: [0.0, 3.8, 5.6, 0.0], gripper: 0.0}
  - {t: 3}
  - {t: 5, arm_q: [0.0, 3.0, 5.12, 0.0]}            # arm on its way
  - {t: 8, arm_q: [0.0, 1.8, 4.4, 0.0]}             # reach the handle
  - {t: 9}
  - {t: 10, gripper: 1.0}                           # grasp (t = 9.5)
  - {t: 11}
  - {t: 12, velocity: [0.15, 0.0]}                  # push: 0.075 + 0.15 × 1.5 + 0.075 = 0.375 m
  - {t: 13.5, velocity: [0.15, 0.0]}
  - {t: 14.5, velocity: [0.0, 0.0]}
  - {t: 15, gripper: 1.0}
  - {t: 16, gripper: 0.0}                           # release (t = 15.5)
  - {t: 19, arm_q: [0.0, 3.8, 5.6, 0.0]}            # arm back to carry
  - {t: 20, velocity: [0.0, 0.15]}                  # side-step left: 0.075 + 0.15 + 0.075 = 0.3 m
  - {t: 21, velocity: [0.0, 0.15]}
  - {t: 22, velocity: [0.0, 0.0]}
  - {t: 23, velocity: [0.0, 0.0]}
  - {t: 24, velocity: [0.3, 0.0]}                   # through: 0.15 + 0.3 × 5 + 0.15 = 1.8 m
  - {t: 29, velocity: [0.3, 0.0]}
  - {t: 30, velocity: [0.0, 0.0]}
