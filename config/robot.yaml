# Production deployment on the robot's onboard computer (installed as /etc/locomanip/robot.yaml and run by
# systemd/locomanip.service). Wall clock; every real-time setting is mandatory (mode: production).
stack: main
mode: production
clock: wall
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
