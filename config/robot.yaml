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
processes: []
