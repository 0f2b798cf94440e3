# A drawer in a cabinet with a cup in it (issue #7 home tasks; the paper's teleoperated experiments of Sec. IV-C open
# drawers): grasp the handle, walk back to pull it open to its 0.3 m end stop, release, step in, take the cup, lift
# it, and walk forward so that the robot's front pushes the drawer shut. Teleop: config/teleop/drawer.yaml; suite:
# config/robustness/drawer.yaml.
#
# Cabinet 0.4 m deep, 0.5 m wide, 0.36 m high, front face 0.72 m ahead; the drawer's opening is 0.12–0.32 m high (the
# robot's head sphere, 0.17–0.27 m, meets its front panel), slide 0.3 m travel, 2 N dry friction, 5 N·s/m damping,
# 1.5 kg. Handle 0.25 m high, 6 cm in front of the panel. The arm pose (0, 1.4, 4.0, 0) puts the end effector 0.64 m
# ahead at z ≈ 0.25 m: 2 cm short of the handle from the start (0.72 − 0.06 − 0.64; the grasp captures within 5 cm).
# With no margin (the cabinet at 0.70) the gripper's fingers, which reach past the end-effector point, struck the
# front panel at the end of the reach and pushed the robot 0.27 m back before the grasp. While the hand holds the
# handle the opening equals the distance walked back, so after the release the cup is P − 0.54 − s ahead of the
# end effector for a cabinet at P and a step-in s, independent of the opening: s = 0.17 m leaves 1 cm (the cup is
# 0.2 kg, 9 cm tall, 10 cm ahead of the drawer's centre toward its front; the hand is 2 cm above its top).
name: drawer
description: cabinet drawer 0.72 m ahead with a cup; open it to its 0.3 m stop, take the cup, push the drawer closed, flat ground
duration_s: 40
terrain: flat
friction: 0.8
grasp_capture_distance_m: 0.05
objects:
  - type: drawer
    name: drawer
    position_m: [0.72, 0.0]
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
