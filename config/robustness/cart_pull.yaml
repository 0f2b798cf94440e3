# Pulling the same 24.4 kg wagon cart back (the paper: "the robot is also capable of pulling the same wagon cart").
name: cart_pull
description: walk backwards at 0.3 m/s for 15 s holding the 24.4 kg cart; pass = cart 2 m or more backwards, no fall.
scenario: ${config_dir}/scenarios/cart_wagon.yaml
teleop: ${config_dir}/teleop/cart_pull.yaml
duration_s: 25
gait: trot
controllers: [decomposition, kinocentroidal]
pass:
  - {key: fell, equals: false}
  - {key: faulted, equals: false}
  - {key: cart_displacement_x_m, max: -2.0}
