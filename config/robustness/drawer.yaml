# Robustness suite: open a drawer, take the cup out of it, push the drawer shut (format: config/robustness/README.md).
name: drawer
description: >-
  Grasp a drawer's handle, walk back to pull it open, release, take the cup from the drawer and walk forward so the
  robot's front pushes the drawer shut, cup in hand (the paper's Sec. IV-C drawer opening, scripted).
scenario: ${config_dir}/scenarios/drawer.yaml
teleop: ${config_dir}/teleop/drawer.yaml
duration_s: 40
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: drawer_grasps, min: 1}
  - {key: cup_grasps, min: 1}
  - {key: drawer_opening_max_m, min: 0.2}
  - {key: drawer_opening_final_m, max: 0.03}
  - {key: cup_held_at_end, equals: true}
