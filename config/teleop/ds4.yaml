# DualShock 4 → reference for locomanip-teleop --source joystick (the paper's mapping). Indices are joydev's for
# the kernel's DualShock 4 drivers (hid-playstation, and hid-sony since Linux 4.10, which follow the kernel's
# gamepad spec): axes 0/1 left stick x/y, 2 L2, 3/4 right stick x/y, 5 R2, 6/7 D-pad x/y; buttons 0 cross,
# 1 circle, 2 triangle, 3 square, 4 L1, 5 R1, 6 L2, 7 R2, 8 share, 9 options, 10 PS, 11 L3, 12 R3. Check a pad
# with `jstest /dev/input/js0`. joydev reports axes in [-32767, 32767], stick y NEGATIVE when pushed up.
#
# Output = scale × deadbanded deflection (deflection in [-1, 1]); the sign of `scale` sets the direction.
axis_max: 32767
deadband: 0.08             # fraction of stick travel read as zero (DS4 sticks rest up to ~5 % off centre)
axes:
  vx:        {axis: 1, scale: -0.5}   # left stick up → forward, up to 0.5 m/s
  vy:        {axis: 0, scale: -0.3}   # left stick left → left, up to 0.3 m/s
  yaw_rate:  {axis: 3, scale: -0.8}   # right stick left → turn left (counter-clockwise), up to 0.8 rad/s
  pitch:     {axis: 4, scale: -0.25}  # right stick up → nose down (positive pitch), up to 0.25 rad
  joint_jog: {axis: 7, scale: -0.3}   # D-pad up → selected arm joint +, 0.3 rad/s while held
buttons:
  previous_joint: 4        # L1: select the previous arm joint (1 → 4 wraps)
  next_joint: 5            # R1: select the next arm joint
  gripper_close: 2         # triangle
  gripper_open: 0          # cross
  estop: 10                # PS: engages the stack's e-stop latch (legs damp, arm holds); `locomanip clear` releases it
gripper_rate: 2.0          # 1/s: the finger target moves to the goal a press set in 0.5 s
height: 0.30               # m (mpc::NmpcReference default)
arm_q_initial: [0.0, 3.8, 5.6, 0.0]   # rad, the NMPC's carry pose
# Jog limits: joints 2 and 3 as config/robot/go2_kinova.yaml; joints 1 and 4 are continuous, kept within ±π.
arm_q_min: [-3.14159, 0.8203, 0.3316, -3.14159]
arm_q_max: [3.14159, 5.4629, 5.9516, 3.14159]
