# Robustness suite push_trunk (config/robustness/): one short lateral push on the trunk (its CoM) while trotting in
# place (the trot starts at 3 s in config/sim.yaml). The push lasts 0.1 s from t = 6 s, so its impulse is
# force_n[1] × 0.1 N·s; the suite bisects force_n[1]. 4 s after the push are left to fall or recover.
name: push_trunk
description: flat ground, trotting in place, 0.1 s lateral (+y) push on the trunk at t = 6 s
duration_s: 10
terrain: flat
friction: 0.8
pushes:
  - {force_n: [0, 100, 0], point: trunk, start_s: 6.0, duration_s: 0.1}
initial:
  pose: standing
