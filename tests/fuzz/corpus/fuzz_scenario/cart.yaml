# Loco-manipulation with a wheeled cart held by the gripper (a connect equality at the handle tip from t = 0).
name: cart
description: 5 kg cart with a 2 kg load, held by the gripper, flat ground
duration_s: 20
terrain: flat
friction: 0.8
cart:
  mass_kg: 5.0
  payload_kg: 2.0
  distance_m: 0.75
  wheel_friction: 0.02
  attached: true
initial:
  pose: standing
