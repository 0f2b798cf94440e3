# Scripted drawer task (scenario config/scenarios/drawer.yaml; suite config/robustness/drawer.yaml). Format:
# config/teleop/README.md. Trot gait throughout. Arm poses: handle/cup (0, 1.4, 4.0, 0) (end effector 0.64 m ahead,
# z ≈ 0.25 m); over-the-panel (0, 1.8, 4.6, 0) (0.57 m ahead, z ≈ 0.38 m, above the 0.32 m front panel); carry
# (0, 3.8, 5.6, 0).
#
# No operator correction: the −0.13 m/s every velocity command carried while the arm was out (t = 5 … 33)
# compensated the decomposition stack's forward creep with the arm extended (0.11–0.16 m/s, pose-dependent: the cup
# miss), gone since its footholds are centred on the whole-robot CoM (issue #7, config/nmpc.yaml
# foothold.com_shift_gain): the velocities below are the net ones the script wants.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27, arm_q: [0.0, 3.8, 5.6, 0.0], gripper: 0.0}
  - {t: 3}
  - {t: 5, arm_q: [0.0, 2.84, 4.96, 0.0]}           # arm on its way
  - {t: 8, arm_q: [0.0, 1.4, 4.0, 0.0]}             # reach the handle
  - {t: 9}
  - {t: 10, gripper: 1.0}                           # grasp the handle (t = 9.5)
  - {t: 11}
  - {t: 12, velocity: [-0.22, 0.0]}                 # walk back, pulling the drawer to its 0.3 m end stop (a
  - {t: 15, velocity: [-0.22, 0.0]}                 #   weaker pull was not enough: the robot stood still, README)
  - {t: 16, velocity: [0.0, 0.0]}
  - {t: 16.2, gripper: 1.0}
  - {t: 17, gripper: 0.0}                           # release the handle (t = 16.6)
  - {t: 17.2}
  - {t: 19, arm_q: [0.0, 1.8, 4.6, 0.0]}             # hand up over the front panel
  - {t: 19.5}
  - {t: 20.5, velocity: [0.1, 0.0]}                 # step in: 0.05 + 0.07 + 0.05 = 0.17 m (scenario: cup 1 cm
  - {t: 21.2, velocity: [0.1, 0.0]}                 #   ahead of the hand then)
  - {t: 22.2, velocity: [0.0, 0.0]}
  - {t: 23}
  - {t: 25, arm_q: [0.0, 1.4, 4.0, 0.0]}             # down to the cup
  - {t: 26, gripper: 0.0}
  - {t: 27, gripper: 1.0}                           # grasp the cup (t = 26.5)
  - {t: 28}
  - {t: 30, arm_q: [0.0, 1.8, 4.6, 0.0]}             # lift it out
  - {t: 33, arm_q: [0.0, 3.8, 5.6, 0.0]}            # carry
  - {t: 33.5, velocity: [0.0, 0.0]}
  - {t: 34.5, velocity: [0.15, 0.0]}                # push the drawer shut: 0.075 + 0.15 × 2.5 + 0.075 = 0.525 m
  - {t: 37.0, velocity: [0.15, 0.0]}                #   (from 0.13 m behind the start; the cabinet front is 0.72 m
  - {t: 38.0, velocity: [0.0, 0.0]}                 #   ahead, the head sphere ~0.33 m ahead of the base)
