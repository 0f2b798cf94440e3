# A hinged push door with a spring-catch latch in a frame (issue #7 home tasks; the paper's teleoperated experiments of
# Sec. IV-C open doors): grasp the handle, push until the latch lets go, release, side-step into the doorway and walk
# through, the body pushing the leaf open. Teleop: config/teleop/door.yaml; suite: config/robustness/door.yaml.
#
# Scaled to the robot: a 0.8 m × 1.2 m, 4 kg leaf (an interior door is ~2 m and 15–25 kg; the Go2 with its arm is
# 0.9 m tall), handle 0.40 m high, 8 cm from the free edge. Latch 3 N·m (a 4.2 N push at the 0.72 m handle radius;
# holds while the leaf is within 0.05 rad of closed), hinge 0.2 N·m dry friction and 0.5 N·m·s/rad damping after
# that. The doorway's centre is 0.31 m to the robot's left so that the handle (0.32 m right of the centre) is straight
# ahead of the hand. The arm pose (0, 1.8, 4.4, 0) puts the end effector 0.64 m ahead at z ≈ 0.41 m, so the door plane
# is 0.70 m ahead (handle 5.5 cm in front of it) and the robot reaches it from where it starts, its head 0.36 m from
# the leaf.
name: door
description: push door (latch 3 N·m, hinge friction 0.2 N·m) 0.7 m ahead; open it and walk through, flat ground
duration_s: 33
terrain: flat
friction: 0.8
grasp_capture_distance_m: 0.05
objects:
  - type: door
    name: door
    position_m: [0.70, 0.31]
    width_m: 0.8
    height_m: 1.2
    mass_kg: 4.0
    hinge_side: left
    opens: push
    hinge_damping: 0.5
    hinge_friction_nm: 0.2
    latch_torque_nm: 3.0
    latch_travel_rad: 0.05
    handle_height_m: 0.40
    handle_inset_m: 0.08
initial:
  pose: standing
