# Scripted pick-and-place (issue #7; the paper's hardware experiment of Sec. IV-C picks and places a bottle): reach
# down to a 0.4 kg box on a low stand in front of the robot, grasp it, carry it ~1.5 m while trotting, place it on a
# table and release it. Teleop script: config/teleop/pick_and_place.yaml; suite: config/robustness/pick_and_place.yaml.
#
# Placement (tools/sim/README.md "Scenario objects", computed with the description's kinematics, trunk at its
# nominal 0.288 m): the arm pose (0, 1.25, 4.45, 0) puts the end effector 0.41 m ahead of the trunk origin at
# z ≈ 0.13 m pointing down, so the box (8 cm cube) stands on a 5 cm stand with its top (the grasp point) at 0.13 m,
# 0.42 m ahead of the start. (0, 1.8, 4.8, 0) puts it 0.50 m ahead at z ≈ 0.36 m: a 0.25 m table top takes the box
# bottom 8 cm below the hand with ~3 cm to spare. The table's near edge is 0.33 m ahead of where the trunk stops.
name: pick_and_place
description: 0.4 kg box from a 5 cm stand onto a 0.25 m table 1.5 m ahead, flat ground
duration_s: 40
terrain: flat
friction: 0.8
grasp_capture_distance_m: 0.05
objects:
  - {type: table, name: stand, height_m: 0.05, half_size_m: [0.06, 0.06], position_m: [0.42, -0.01]}
  - {type: box, name: box, half_size_m: [0.04, 0.04, 0.04], mass_kg: 0.4, position_m: [0.42, -0.01, 0.05]}
  - {type: table, name: table, height_m: 0.25, half_size_m: [0.25, 0.35], position_m: [2.08, 0.0]}
initial:
  pose: standing
