# Simulation deployment: the whole stack on one machine against the MuJoCo simulator, on the lockstep clock
# (deterministic, faster than real time). `locomanip run` uses this file by default;
# `locomanip supervisor --config config/sim.yaml` runs it until SIGTERM. Variables can be set with
# `locomanip run --scenario F --seed N --record-video F` or `--var NAME=VALUE`.
stack: main
mode: simulation          # real-time settings that fail are warnings, not errors
clock: lockstep
variables:
  scenario: ${config_dir}/scenarios/trot_blocks.yaml  # lying start, the paper's random blocks over 10 m along +x
  teleop: ${config_dir}/teleop/trot_forward.yaml      # references: stand 3 s, ramp to 0.5 m/s, hold until 30 s
  seed: "0"
  # The world the stack meets (config/worlds/: ideal | realistic; `locomanip run --world`): compute latency on the
  # lockstep clock, sensor noise and delay, actuator limits and lag, terrain friction draws.
  world: ${config_dir}/worlds/ideal.yaml
  out_dir: out/run
  video: ""
  dds_domain: "1"          # DDS domain of the simulated robot (parallel runs need one each)
  nmpc_iterations: "20"    # solver iterations per NMPC cycle (Riccati IPM: ~0.8 ms each; Ipopt: ~14 ms)
  nmpc_solver: ""          # ipopt | riccati (the baseline: ipopt only); "" = the NMPC config's `solver`
  nmpc_warm_start: valid   # what seeds the next solve: valid (the newest valid solution) | iterate (the newest
                           # iterate, valid or not: real-time iterations; mpc/process/nmpc_process_io.hpp)
  wbc_dump: ""             # file for the WBC's QP inputs (locomanip bench wbc records a trot with it); "" = off
  controller: wbc          # the leg controller process locomanip-<controller>: wbc (NMPC + WBC) | stand
  nmpc: nmpc               # the NMPC process locomanip-<nmpc>: nmpc (decomposition) | nmpc-kinocentroidal (baseline)
  arm_pd_config: ""        # WBC arm joint PD gains (the arm_pd section of this file, e.g. kinocentroidal.yaml); "" = none
  # The WBC's QP model (wbc/README.md "Two models"): full (22 DoF, arm included) | locomotion (the 18-DoF quadruped,
  # the arm as a known wrench at its mount, from arm_wrench: plan = the plan's λ_int (decomposition), gravity = the
  # arm's weight at its measured joints (the baseline: `locomanip run --controller kinocentroidal` sets it), none =
  # the no-arm-wrench ablation). arm_wrench is not used by the full model.
  wbc_model: full
  arm_wrench: plan
  wbc_late_lift_off_force: "0"   # contact feedback (wbc/whole_body/late_lift_off.hpp): a swing onset waits while
                                 # the foot carries more than this (LowState foot force; the simulator's are N); 0: off
  wbc_inject_qp_failure: none   # fault injection: settling = every settling QP counts as failed (force fallback)
  gait: trot               # contact schedule of estimator, NMPC and WBC: trot | stand
  gait_start: "3.0"        # s of clock time: all feet stand before (stand-up takes 2 s after arming)
  # Perturbed repeats (`bench terrain --repeats K`, tools/bench/episode_statistics.hpp): added to the scenario's
  # initial base pose (dx, dy m; roll, pitch, yaw rad), and the teleop script's delay (s). Zero: the nominal run.
  initial_perturbation: "0,0,0,0,0"
  command_offset_s: "0"
  # CPU affinity ("0,1"; "" = none): the NMPC and the rest of the stack. `bench terrain --clock wall` gives the NMPC
  # a CPU of its own, as on the robot, where no simulator shares it (tools/bench/README.md).
  nmpc_cpus: ""
  stack_cpus: ""
  # Real-time settings (config/robot.yaml's on the robot; none here, as a simulation need not be real time).
  # `locomanip bench rt` sets them as on the robot: SCHED_FIFO priorities (0: none) and mlockall.
  rt_fifo_sim: "0"
  rt_fifo_supervisor: "0"
  rt_fifo_drivers: "0"
  rt_fifo_estimator: "0"
  rt_fifo_controller: "0"
  rt_fifo_nmpc: "0"
  rt_fifo_teleop: "0"
  rt_lock_memory: "false"
  # The supervisor's bound on the key channels (go2.state, arm.state, estimate, go2.command) and the arm driver's
  # link-lost bound: 100 ms here, as this VM stalls processes for ms (platform.md); the robot's are 20 and 50 ms
  # (config/robot.yaml; `locomanip bench faults --robot-bounds` runs with those).
  key_channel_ms: "100"
  link_lost_ms: "100"
  # The Kinova driver's cycles this long after the 2 ms grid (wall clock; `locomanip bench rt --var ...` tries it):
  # the one 500 Hz stage still on the grid wakes at the instants the simulator's steps start.
  kinova_grid_offset_us: "0"
supervisor:
  rate_hz: 100
  rt: {fifo_priority: "${rt_fifo_supervisor}", lock_memory: "${rt_lock_memory}"}
  startup_timeout_s: 30
  hang_timeout_s: 2.0
  rate_tolerance: 0.25
  rate_grace_s: 2
  auto_arm: true           # in simulation the stack arms itself; on the robot arming is an operator action
  evict_after_s: 5
  # Settle, then damp: a fault of a process with `fault_response: settle` (its loss leaves the leg chain working)
  # or a soft `locomanip damp` while ARMED/RUNNING first passes SETTLING for this long, in which the Go2 driver
  # lowers the legs to the rest pose itself (its --settle-s, 1 s), then DAMPING (daemon/README.md).
  settle_s: 1.5
processes:
  # The simulator is the robot (Unitree SDK2 DDS on domain 1 over lo, the arm's CAN frames over the stand-in link)
  # and owns simulated time.
  - name: sim
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_sim}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-sim
    rate_hz: 1000
    clock_master: true
    args: ["--scenario", "${scenario}", "--seed", "${seed}", "--out-dir", "${out_dir}", "--duration", "0",
           "--dds-domain", "${dds_domain}",
           "--record-video", "${video}", "--world", "${world}", "--initial-perturbation", "${initial_perturbation}"]
  - name: go2-driver
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_drivers}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-go2-driver
    rate_hz: 500
    rank: 0
    # Supervisor staleness bound of the output gates: 3 s here, as this VM stalls processes for hundreds of ms
    # under load (platform.md) and a simulated robot that damps for it falls; the robot deployment keeps 200 ms.
    args: ["--domain", "${dds_domain}", "--interface", "lo", "--check-head", "--supervisor-timeout-ms", "3000"]
    channels:
      - {name: go2.state, max_age_ms: "${key_channel_ms}"}   # generous: this VM has ms-long hiccups (platform.md)
  - name: kinova-driver
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_drivers}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-kinova-driver
    rate_hz: 500
    rank: 0
    # --link-lost-ms: as generous as the channels here (this VM has ms-long hiccups); the robot's 50.
    args: ["--transport", "datagram", "--supervisor-timeout-ms", "3000", "--link-lost-ms", "${link_lost_ms}",
           "--grid-offset-us", "${kinova_grid_offset_us}"]
    fault_response: settle   # the legs still work without the arm driver (the arm's own brakes hold it)
    channels:
      - {name: arm.state, max_age_ms: "${key_channel_ms}"}
  # References (ipc::Reference on "reference") from a scripted trajectory; `--source joystick` or `remote` for a
  # DualShock 4 or the Go2's own remote (drivers/teleop/README.md). Rank 1: it runs before the NMPC in each step.
  - name: teleop
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_teleop}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-teleop
    rate_hz: 50
    rank: 1
    critical: false
    args: ["--source", "script", "--script", "${teleop}", "--time-offset", "${command_offset_s}"]
  # Base state estimator: go2.state → estimate (ipc/messages/estimate.hpp), with the contact schedule the NMPC
  # and the WBC use (same gait, same start time, timing from config/nmpc.yaml).
  - name: estimator
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_estimator}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-estimator
    rate_hz: 500
    rank: 1
    args: ["--gait", "${gait}", "--gait-start-s", "${gait_start}"]
    fault_response: settle   # the Go2 driver settles on joint encoders alone
    channels:
      # 100 ms as the others: at 20 ms a wall-clock run over blocks faulted on a 20.6 ms old estimate (a VM stall);
      # the WBC itself holds a safe stance after 20 ms without one (locomanip-wbc --estimate-timeout-ms).
      - {name: estimate, max_age_ms: "${key_channel_ms}"}
  # The NMPC: estimate + arm.state + reference → nmpc.plan (ipc/messages/plan.hpp). Not critical: when it dies or
  # its plans go stale the WBC tracks the last plan for a bounded time and then holds a safe stance (wbc/README.md)
  # while the supervisor restarts it. Rate: on the lockstep clock simulated time waits for its solve (Riccati ~2–4 ms of wall time, Ipopt ~20 ms),
  # so its achieved rate in simulated time is exactly 60 Hz and the supervisor's rate_tolerance holds; on the wall
  # clock a solve longer than the period skips cycles (the rate check would then flag it: non-critical, a warning).
  # On the lockstep clock it has no wall-clock deadline (determinism), only the iteration cap (${nmpc_iterations}),
  # unless the world models compute latency: then the modelled solve time decides the deadline (one period) and
  # when the plan becomes visible (mpc/process/compute_latency.hpp).
  - name: nmpc
    rt: {cpus: "${nmpc_cpus}", fifo_priority: "${rt_fifo_nmpc}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-${nmpc}
    rate_hz: 60
    rank: 2
    critical: false
    args: ["--gait", "${gait}", "--gait-start-s", "${gait_start}", "--max-iterations", "${nmpc_iterations}",
           "--world", "${world}", "--solver", "${nmpc_solver}",
           "--warm-start-from", "${nmpc_warm_start}"]
  # The leg (and arm) controller: locomanip-wbc (eq. (12) QP tracking nmpc.plan; the stand controller until a
  # valid plan arrives) or locomanip-stand.
  - name: controller
    rt: {cpus: "${stack_cpus}", fifo_priority: "${rt_fifo_controller}", lock_memory: "${rt_lock_memory}"}
    executable: locomanip-${controller}
    rate_hz: 500
    rank: 3
    args: ["--gait", "${gait}", "--gait-start-s", "${gait_start}", "--supervisor-timeout-ms", "3000",
           "--dump-inputs", "${wbc_dump}", "--arm-pd-config", "${arm_pd_config}", "--world", "${world}",
           "--wbc-model", "${wbc_model}", "--arm-wrench", "${arm_wrench}",
           "--inject-qp-failure", "${wbc_inject_qp_failure}", "--late-lift-off-force", "${wbc_late_lift_off_force}"]
    fault_response: settle
    channels:
      - {name: go2.command, max_age_ms: "${key_channel_ms}"}
