# Trotting over the random blocks (seed 0) at 0.5 m/s with an unknown 1 kg payload in the gripper: the paper's
# Fig. 3(b) / Fig. 4(a) experiment. Format: config/robustness/README.md.
name: unknown_payload_blocks
description: trot_blocks terrain (seed 0), 0.5 m/s, unmodelled 1 kg payload at the hand; reach 10 m without a fall.
scenario: ${config_dir}/scenarios/payload_blocks.yaml
teleop: ${config_dir}/teleop/trot_forward.yaml
duration_s: 30
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
  - {key: distance_m, min: 10.0}
