# The paper's rough-terrain trial: 20 random blocks (height 1–3 cm, width 10–20 cm, length 1–7 m) laid ACROSS the
# walking direction over 10 m along +x (block centres x in [0.5, 10.5] m, y in [-0.5, 0.5] m). --seed changes the
# layout; the same seed always gives the same blocks.
name: trot_blocks
description: random block terrain over 10 m along +x, trotting
duration_s: 30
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
initial:
  pose: lying           # the main job: stand up, then trot across the blocks
