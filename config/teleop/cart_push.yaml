# Scripted reference of the robustness suite cart_push (format: config/teleop/README.md): stand 3 s, ramp to
# 0.3 m/s forward over 2 s, hold until 20 s, ramp down to 0 by 22 s. Slower than trot_forward.yaml's 0.5 m/s
# (a scripted-reference choice for the 24.4 kg cart, not a controller change).
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27}
  - {t: 3}
  - {t: 5, velocity: [0.3, 0.0]}
  - {t: 20}
  - {t: 22, velocity: [0.0, 0.0]}
