# Production deployment on the robot's onboard computer (installed as /etc/locomanip/robot.yaml and run by
# systemd/locomanip.service). Wall clock; every real-time setting is mandatory (mode: production).
stack: main
mode: production
clock: wall
# The robot's links, for the preflight (`locomanip check`, and the supervisor at start-up: daemon/preflight/README.md)
# and for the drivers' args once the processes are listed: the NIC wired to the robot (the one `ip -br addr` shows
# with 192.168.123.x: change it to yours), the real robot's DDS domain, the subnet that NIC must be in (the robot is
# 192.168.123.161, go2.md §1.10), the arm's SocketCAN interface.
variables:
  dds_interface: eth0
  dds_domain: "0"
  robot_subnet: 192.168.123.0/24
  can_interface: can0
  require_isolated_cpus: "false"   # "true": a pinned CPU outside isolcpus= is a problem, not a warning
  # The bring-up steps of docs/robot.md: `controller: stand` (the stand controller alone: the first power-on, in a
  # harness), then `controller: wbc` (NMPC + WBC, the arm torques of the plan). Pass them to the unit with
  # `locomanip supervisor --config /etc/locomanip/robot.yaml --var controller=stand`, or edit them here.
  controller: wbc
  # stand: all four feet down (the WBC balances, the arm moves); trot: on the wall clock the trot's phase is a
  # function of the monotonic clock, so the robot steps (in place at zero command) as soon as the WBC tracks.
  gait: stand
  nmpc_iterations: "20"
  nmpc_solver: ""          # ipopt | riccati; "" = config/nmpc.yaml's solver
  wbc_model: full          # full (22 DoF) | locomotion (18 DoF, the arm as the plan's wrench: arm_wrench)
  arm_wrench: plan
  # The controllers read one thing from a world file on the wall clock: the arm's identified rotor inertia
  # (config/worlds/README.md "armature"); its compute-latency model applies on the lockstep clock only.
  world: ${config_dir}/worlds/realistic.yaml
  # References: the Go2's own remote (its bytes in rt/lowstate) or a DualShock 4 on /dev/input/js0
  # (drivers/teleop/README.md): teleop_source remote | joystick, with its mapping file.
  teleop_source: remote
  teleop_mapping: ${config_dir}/teleop/go2_remote.yaml
  # CPU affinity ("2,3"; "" = none). On the Go2 EDU's Jetson give the NMPC a core of its own and the 500 Hz chain
  # another; with `isolcpus=` on the kernel command line set require_isolated_cpus: "true".
  stack_cpus: ""
  nmpc_cpus: ""
supervisor:
  rate_hz: 100
  startup_timeout_s: 30
  hang_timeout_s: 0.1
  rate_tolerance: 0.2
  rate_grace_s: 2
  auto_arm: false           # arming is an operator action: `locomanip arm`
  rearm_after_fault: false
  rt: {lock_memory: true, fifo_priority: 50, cpus: [0]}
  settle_s: 1.5             # settle, then damp (daemon/README.md): give estimator, controller, arm driver
                            # `fault_response: settle`; the Go2 driver and the robot link damp at once
# SCHED_FIFO priorities: the 500 Hz chain (drivers 90, estimator 85, controller 80) above the supervisor (50), the
# NMPC (45, its solves take milliseconds) and teleop (40) below it. Key channels are watched at 20 ms (10 cycles of
# the 500 Hz chain); the drivers damp on their own after --command-timeout-ms / --supervisor-timeout-ms.
processes:
  - name: go2-driver
    executable: locomanip-go2-driver
    rate_hz: 500
    rt: {lock_memory: true, fifo_priority: 90, cpus: "${stack_cpus}"}
    args: ["--domain", "${dds_domain}", "--interface", "${dds_interface}"]
    channels:
      - {name: go2.state, max_age_ms: 20}
  - name: kinova-driver
    executable: locomanip-kinova-driver
    rate_hz: 500
    rt: {lock_memory: true, fifo_priority: 90, cpus: "${stack_cpus}"}
    args: ["--transport", "socketcan", "--can-interface", "${can_interface}"]
    fault_response: settle   # the legs still work without the arm driver (the arm's own brakes hold it)
    channels:
      - {name: arm.state, max_age_ms: 20}
  - name: teleop
    executable: locomanip-teleop
    rate_hz: 50
    critical: false          # without references the NMPC holds the last one, then stands (reference timeout)
    rt: {lock_memory: true, fifo_priority: 40, cpus: "${stack_cpus}"}
    args: ["--source", "${teleop_source}", "--mapping", "${teleop_mapping}"]
  - name: estimator
    executable: locomanip-estimator
    rate_hz: 500
    rt: {lock_memory: true, fifo_priority: 85, cpus: "${stack_cpus}"}
    args: ["--gait", "${gait}", "--robot", "${config_dir}/robot/go2_kinova.yaml", "--nmpc-config",
           "${config_dir}/nmpc.yaml"]
    fault_response: settle   # the Go2 driver settles on joint encoders alone
    channels:
      - {name: estimate, max_age_ms: 20}
  - name: nmpc
    executable: locomanip-nmpc
    rate_hz: 60
    critical: false          # the WBC holds the last plan for a bounded time, then a safe stance (wbc/README.md)
    rt: {lock_memory: true, fifo_priority: 45, cpus: "${nmpc_cpus}"}
    args: ["--gait", "${gait}", "--max-iterations", "${nmpc_iterations}", "--solver", "${nmpc_solver}",
           "--robot", "${config_dir}/robot/go2_kinova.yaml", "--nmpc-config", "${config_dir}/nmpc.yaml",
           "--world", "${world}"]
  - name: controller
    executable: locomanip-${controller}
    rate_hz: 500
    rt: {lock_memory: true, fifo_priority: 80, cpus: "${stack_cpus}"}
    args: ["--gait", "${gait}", "--robot", "${config_dir}/robot/go2_kinova.yaml", "--world", "${world}",
           "--wbc-model", "${wbc_model}", "--arm-wrench", "${arm_wrench}"]
    fault_response: settle
    channels:
      - {name: go2.command, max_age_ms: 20}
