# Scripted pick-and-place (scenario config/scenarios/pick_and_place.yaml; suite config/robustness/pick_and_place.yaml).
# Format: config/teleop/README.md. Trot gait throughout (deployment variable gait=trot): the robot steps in place while
# it reaches, so the grasp sees the trot's sway (the 5 cm capture distance covers it).
#
# Arm poses (computed with the description's kinematics at the nominal trunk height, tools/sim/README.md "Scenario
# objects"): carry (0, 3.8, 5.6, 0); grasp (0, 1.25, 4.45, 0): end effector 0.41 m ahead, z ≈ 0.13 m, pointing down
# at the box top; hold (0, 2.0, 5.0, 0): 0.48 m ahead, z ≈ 0.44 m (box bottom 0.36 m, above the 0.25 m table);
# place (0, 1.8, 4.8, 0): 0.50 m ahead, z ≈ 0.36 m (box bottom ≈ 3 cm above the table top).
#
# No operator correction: the −0.13 m/s this script carried while the arm was out compensated the decomposition
# stack's forward creep with the arm extended (0.11–0.16 m/s), gone since its footholds are centred on the
# whole-robot CoM (issue #7, config/nmpc.yaml foothold.com_shift_gain; < 0.01 m/s measured): zero means stand still.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27, arm_q: [0.0, 3.8, 5.6, 0.0], gripper: 0.0}
  - {t: 3}                                           # stand up, settle
  - {t: 5, arm_q: [0.0, 2.78, 5.14, 0.0]}            # arm on its way
  - {t: 8, arm_q: [0.0, 1.25, 4.45, 0.0]}             # reach down to the box (from t = 3)
  - {t: 9}
  - {t: 10, gripper: 1.0}                            # close (grasp at 0.5, t = 9.5)
  - {t: 11}
  - {t: 15, arm_q: [0.0, 2.0, 5.0, 0.0]}              # lift it
  - {t: 16}
  - {t: 17, velocity: [0.3, 0.0]}                    # walk: 0.15 + 0.3 × 4 + 0.15 = 1.5 m commanded
  - {t: 21, velocity: [0.3, 0.0]}
  - {t: 22, velocity: [0.0, 0.0]}
  - {t: 23}
  - {t: 26, arm_q: [0.0, 1.8, 4.8, 0.0]}              # lower it over the table
  - {t: 27, gripper: 1.0}
  - {t: 28, gripper: 0.0}                            # release (at 0.5, t = 27.5)
  - {t: 29}
  - {t: 32, arm_q: [0.0, 3.8, 5.6, 0.0], velocity: [0.0, 0.0]}   # arm back to carry
