# Robustness suite push_end_effector (config/robustness/): as push_trunk.yaml, but the 0.1 s lateral (+y) push acts
# on the end effector (the arm's tip, in its carry pose above the trunk), so it also twists the robot about its
# roll and yaw axes. Impulse = force_n[1] × 0.1 N·s; the suite bisects force_n[1].
name: ee_push_50
description: flat ground, trotting in place, 0.1 s lateral (+y) push on the end effector at t = 6 s
duration_s: 10
terrain: flat
friction: 0.8
pushes:
  - {force_n: [0, 50, 0], point: end_effector, start_s: 6.0, duration_s: 0.1}
initial:
  pose: standing
