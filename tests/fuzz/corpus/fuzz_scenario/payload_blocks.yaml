# Robustness suite unknown_payload_blocks (config/robustness/): the paper's rough-terrain trial (trot_blocks.yaml:
# 20 random blocks of 1–3 cm over 10 m along +x) while the gripper holds an unknown 1 kg payload (the paper's
# Fig. 3(b) experiment). The payload is rigidly attached to the hand; the NMPC's model does not include it.
# Seed 0 (config/sim.yaml's `seed` variable, also 0 by default, wins over this one).
name: payload_blocks
description: random blocks over 10 m (seed 0) with an unmodelled 1 kg payload in the gripper
duration_s: 30
seed: 0
terrain: blocks
blocks:
  count: 20
  height_m: [0.01, 0.03]
  width_m: [0.10, 0.20]
  length_m: [1.0, 7.0]
  region_x_m: [0.5, 10.5]
  region_y_m: [-0.5, 0.5]
  layout: across
friction: 0.6
payload:
  mass_kg: 1.0
  offset_m: [0, 0, 0.02]
  size_m: 0.04
initial:
  pose: lying           # stand up, then trot across the blocks (as trot_blocks.yaml)
