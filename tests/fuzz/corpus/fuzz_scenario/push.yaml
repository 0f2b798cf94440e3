# Disturbance rejection: lateral and longitudinal pushes on the trunk and one on the end effector.
name: push
description: pushes on the trunk (lateral, then longitudinal) and on the end effector, flat ground
duration_s: 12
terrain: flat
friction: 0.8
pushes:
  - {force_n: [0, 40, 0], point: trunk, start_s: 3.0, duration_s: 0.2}
  - {force_n: [-40, 0, 0], point: trunk, start_s: 6.0, duration_s: 0.2}
  - {force_n: [0, -15, 0], point: end_effector, start_s: 9.0, duration_s: 0.3}
initial:
  pose: standing
