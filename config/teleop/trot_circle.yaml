# Scripted reference for long wall-clock runs on flat ground (`locomanip bench rt`): stand 3 s, then trot a circle
# of about 1 m radius (0.3 m/s forward, 0.3 rad/s counter-clockwise) for as long as the run lasts, so a 10 min
# run stays near the origin instead of trotting 180 m away. Format: config/teleop/README.md.
keyframes:
  - {t: 0, velocity: [0.0, 0.0], height: 0.27}   # CoM height of the nominal stance (trunk 0.288 m)
  - {t: 3}                                       # stand: 0 m/s held from 0 to 3 s
  - {t: 5, velocity: [0.3, 0.0], yaw_rate: 0.3}  # ramp 3 → 5 s, then held for the rest of the run
