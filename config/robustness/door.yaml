# Robustness suite: open a latched hinged door and walk through (format: config/robustness/README.md).
name: door
description: >-
  Grasp the handle of a push door held by a 3 N·m spring latch, push it past the latch, release, side-step into the
  doorway and walk through, the body pushing the leaf open (the paper's Sec. IV-C door opening, scripted).
scenario: ${config_dir}/scenarios/door.yaml
teleop: ${config_dir}/teleop/door.yaml
duration_s: 33
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: door_grasps, min: 1}
  - {key: door_latch_released, equals: true}
  - {key: door_angle_max_rad, min: 1.05}
  - {key: door_base_past_frame_m, min: 0.3}
