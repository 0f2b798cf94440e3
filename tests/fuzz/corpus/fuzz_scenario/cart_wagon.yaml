# Robustness suites cart_push / cart_pull (config/robustness/): the paper's wagon cart experiment (Fig. 3(c)): a
# 13 kg cart carrying an 11.4 kg load, 24.4 kg in all, about 125 % of the composite robot's mass (the paper: "about
# 19.4 kg"; this model's Go2 15.2 kg + arm 3.9 kg = 19.1 kg), held by the gripper from t = 0 and unmodelled (the NMPC
# does not know it). Low-friction wheels: the cart rolls when the robot walks.
name: cart_wagon
description: 13 kg wagon cart with an 11.4 kg load held by the gripper, flat ground
duration_s: 25
terrain: flat
friction: 0.8
cart:
  mass_kg: 13.0
  payload_kg: 11.4
  distance_m: 0.75
  wheel_friction: 0.02
  attached: true
initial:
  pose: standing
