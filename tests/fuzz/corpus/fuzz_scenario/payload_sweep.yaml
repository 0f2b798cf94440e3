# Robustness suite payload_sweep (config/robustness/): a payload rigidly attached to the hand (unmodelled) while
# trotting in place for 10 s (trot from 3 s to 13 s). The suite bisects payload.mass_kg (the scenario allows
# (0, 20] kg).
name: payload_sweep
description: flat ground, trotting in place 10 s with an unmodelled payload in the gripper
duration_s: 13
terrain: flat
friction: 0.8
payload:
  mass_kg: 1.0
  offset_m: [0, 0, 0.02]
  size_m: 0.04
initial:
  pose: standing
