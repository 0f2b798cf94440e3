# Issue #17 point 3: a fixed end-effector push of 25 N for 0.1 s (impulse 2.5 N·s), pass or fail, for the armature grid.
name: ee_push_25
description: trotting in place, one 0.1 s lateral push of 25 N on the end effector at t = 6 s
scenario: /tmp/s18-ee-grid/scen_25.yaml
teleop: ${config_dir}/teleop/stand.yaml
duration_s: 10
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
