# Scripted reference of the robustness suite cart_pull (format: config/teleop/README.md): stand 3 s, ramp to
# 0.3 m/s backwards over 2 s, hold until 20 s, ramp down to 0 by 22 s: the robot walks back, pulling the cart it
# holds.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27}
  - {t: 3}
  - {t: 5, velocity: [-0.3, 0.0]}
  - {t: 20}
  - {t: 22, velocity: [0.0, 0.0]}
