# Go2 wireless remote → reference for locomanip-teleop --source remote (drivers/teleop/go2_remote.hpp has the byte
# layout). Sticks read [-1, 1], x positive right, y positive up; output = scale × deadbanded deflection.
deadband: 0.05
axes:
  vx:       {stick: ly, scale: 0.5}    # left stick up → forward, up to 0.5 m/s
  vy:       {stick: lx, scale: -0.3}   # left stick left → left
  yaw_rate: {stick: rx, scale: -0.8}   # right stick left → turn left
  pitch:    {stick: ry, scale: 0.25}   # right stick up → nose down
height: 0.30
arm_q: [0.0, 3.8, 5.6, 0.0]
gripper: 0.0
estop: [L2, R2]            # both triggers held: the stack's e-stop latch (our choice; `locomanip clear` releases it)
