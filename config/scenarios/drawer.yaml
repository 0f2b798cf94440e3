# A drawer in a cabinet with a cup in it (issue #7 home tasks; the paper's teleoperated experiments of Sec. IV-C open
# drawers): grasp the handle, walk back to pull it 0.25 m open, release, step in, take the cup, lift it, and walk
# forward so that the robot's front pushes the drawer shut. Teleop: config/teleop/drawer.yaml; suite:
# config/robustness/drawer.yaml.
#
# Cabinet 0.4 m deep, 0.5 m wide, 0.36 m high, front face 0.70 m ahead; the drawer's opening is 0.12–0.32 m high (the
# robot's head sphere, 0.17–0.27 m, meets its front panel), slide 0.3 m travel, 2 N dry friction, 5 N·s/m damping,
# 1.5 kg. Handle 0.25 m high, 6 cm in front of the panel. The arm pose (0, 1.4, 4.0, 0) puts the end effector 0.64 m
# ahead at z ≈ 0.25 m: at the handle from the start (0.70 − 0.06 − 0.64 = 0), and — after 0.25 m back and 0.15 m
# forward — 2 cm above the cup's top (a 0.2 kg cup 9 cm tall, 10 cm ahead of the drawer's centre, toward its front).
name: drawer
description: cabinet drawer 0.7 m ahead with a cup; open it 0.25 m, take the cup, push the drawer closed, flat ground
duration_s: 40
terrain: flat
friction: 0.8
grasp_capture_distance_m: 0.05
objects:
  - type: drawer
    name: drawer
    position_m: [0.70, 0.0]
    cabinet_size_m: [0.4, 0.5, 0.36]
    cavity_z_m: [0.12, 0.32]
    mass_kg: 1.5
    slide_friction_n: 2.0
    slide_damping: 5.0
    travel_m: 0.3
    handle_height_m: 0.25
  - {type: cup, name: cup, in_drawer: drawer, position_m: [-0.10, -0.01], radius_m: 0.03, height_m: 0.09, mass_kg: 0.2}
initial:
  pose: standing
