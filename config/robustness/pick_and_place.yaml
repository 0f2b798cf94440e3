# Robustness suite: scripted pick-and-place (format: config/robustness/README.md; runner: locomanip bench robustness).
name: pick_and_place
description: >-
  Reach down to a 0.4 kg box on a 5 cm stand, grasp it, carry it 1.5 m while trotting and place it on a 0.25 m table
  (the paper's Sec. IV-C bottle pick-and-place, scripted; the box's mass is not told to the NMPC).
scenario: ${config_dir}/scenarios/pick_and_place.yaml
teleop: ${config_dir}/teleop/pick_and_place.yaml
duration_s: 36
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: box_grasps, min: 1}
  - {key: box_on_table, equals: true}
  - {key: box_held_at_end, equals: false}
  - {key: distance_m, min: 1.0, max: 2.5}
