# A 1 kg payload held at the end effector (rigidly attached to the hand), flat ground.
name: payload_1kg
description: 1 kg cube at the end effector, flat ground
duration_s: 20
terrain: flat
friction: 0.8
payload:
  mass_kg: 1.0
  offset_m: [0, 0, 0.02]
  size_m: 0.04
initial:
  pose: standing
