# Pushing the 13 kg wagon cart loaded with 11.4 kg (24.4 kg, about 125 % of the composite robot's 19.4 kg in the
# paper), unmodelled, held by the gripper: the paper's Fig. 3(c) / Fig. 4(b) experiment.
name: cart_push
description: walk forward at 0.3 m/s for 15 s holding the 24.4 kg cart; pass = cart 2 m or more forward, no fall.
scenario: ${config_dir}/scenarios/cart_wagon.yaml
teleop: ${config_dir}/teleop/cart_push.yaml
duration_s: 25
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
  - {key: cart_displacement_x_m, min: 2.0}
