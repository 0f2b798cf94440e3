# config/robot.yaml's real-time settings on the simulator's deployment: every process at the robot's SCHED_FIFO
# priority, with mlockall; the simulator (the robot's stand-in) above everything of ours. What `locomanip bench rt`
# and `locomanip bench faults --robot-bounds` run with; tests/tools/common/robot_rt_preset_test.cpp holds these
# numbers to config/robot.yaml's, so the two cannot drift apart. Format: config/presets/README.md.
name: robot_rt
description: config/robot.yaml's SCHED_FIFO priorities and mlockall on the simulator's deployment
variables:
  rt_fifo_sim: 95            # the robot's own firmware: nothing of ours may preempt the robot's stand-in
  rt_fifo_drivers: 90        # robot.yaml: go2-driver, kinova-driver
  rt_fifo_estimator: 85      # robot.yaml: estimator
  rt_fifo_controller: 80     # robot.yaml: controller (the WBC, or the stand controller)
  rt_fifo_supervisor: 50     # robot.yaml: supervisor.rt
  rt_fifo_nmpc: 45           # robot.yaml: nmpc (its solves take milliseconds: below the 500 Hz chain)
  rt_fifo_teleop: 40         # robot.yaml: teleop
  rt_lock_memory: "true"     # robot.yaml: lock_memory everywhere
