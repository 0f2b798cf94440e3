# Push recovery at the end effector: as push_trunk.yaml, the 0.1 s lateral push on the arm's tip.
name: push_end_effector
description: trotting in place, one 0.1 s lateral (+y) push on the end effector at t = 6 s; survive = no fall, no fault until 10 s.
scenario: ${config_dir}/scenarios/push_end_effector.yaml
teleop: ${config_dir}/teleop/stand.yaml
duration_s: 10
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
bisect:
  parameter: pushes[0].force_n[1]
  report_as: {name: impulse_Ns, scale: 0.1}
  low: 0
  high: 1600
  resolution: 12.5
