# In-place trot under a sustained lateral push: 20 N (≈ 10 % of the robot's weight, 19.6 kg) on the trunk along +y
# for 5 s, from t = 5 s (the trot starts at 3 s in config/sim.yaml). The closed-loop test runs it with
# config/teleop/stand.yaml (zero velocity). Change force_n to test other magnitudes.
name: trot_push_lateral
description: flat ground, 20 N lateral push on the trunk for 5 s while trotting in place
duration_s: 14
terrain: flat
friction: 0.8
pushes:
  - {force_n: [0, 20, 0], point: trunk, start_s: 5.0, duration_s: 5.0}
initial:
  pose: standing
