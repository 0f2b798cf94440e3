# Push recovery at the trunk: the largest lateral impulse survived while trotting in place, by bisection of the
# force of a 0.1 s push (impulse = force × 0.1 s). The paper's Fig. 3(g) / Fig. 4(c) experiment, as a measurement.
name: push_trunk
description: trotting in place, one 0.1 s lateral (+y) push on the trunk at t = 6 s; survive = no fall, no fault until 10 s.
scenario: ${config_dir}/scenarios/push_trunk.yaml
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
