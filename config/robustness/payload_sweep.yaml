# Payload sweep: the heaviest unmodelled gripper payload carried for 10 s while trotting in place, by bisection of
# the payload's mass (the scenario format allows up to 20 kg).
name: payload_sweep
description: trotting in place from 3 s to 13 s with a payload rigidly attached to the hand; carried = no fall (the payload touching the ground counts), no fault.
scenario: ${config_dir}/scenarios/payload_sweep.yaml
teleop: ${config_dir}/teleop/stand.yaml
duration_s: 13
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
bisect:
  parameter: payload.mass_kg
  report_as: {name: payload_kg, scale: 1}
  low: 0.1
  high: 20
  resolution: 0.25
