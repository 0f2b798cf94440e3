# Which factor decides the paper's comparison (issue 18, "Ablations"): one factor at a time from the realistic
# world, plus the paper's conditions. `tools/bench/ablation.py --matrix config/ablation/paper_factors.yaml`
# runs every cell as one `locomanip bench terrain` campaign (both controllers, the same seeds), each in its own
# folder, and writes the table (ablation.md, ablation.json). Paths are relative to this repository's root.
name: paper_factors
description: one factor at a time from the realistic world, plus the paper cell
common: [--controller, both, --world, realistic, --clock, lockstep]
cells:
  - name: realistic
    what: the realistic world (config/worlds/realistic.yaml), full WBC, carry pose, no payload
    args: []
  - name: wbc-locomotion
    what: "18-DoF locomotion WBC, the arm a known wrench: the plan's lambda_int (decomposition), its gravity wrench (baseline)"
    args: [--var, wbc_model=locomotion]
  - name: wbc-locomotion-no-arm-wrench
    what: 18-DoF locomotion WBC, no arm wrench at all
    args: [--var, wbc_model=locomotion, --var, arm_wrench=none]
  - name: latency-none
    what: no compute latency (outputs visible at once, as the lockstep clock used to give)
    args: [--world-set, compute.mode=none]
  - name: latency-paper-cpu
    what: compute latency restated for the paper's i9-12900F (cpu_scale 1.56)
    args: [--world-set, compute.cpu_scale=1.56]
  - name: arm-motion
    what: the arm moving during the walk (config/teleop/trot_forward_arm_motion.yaml)
    args: [--teleop, config/teleop/trot_forward_arm_motion.yaml]
  - name: payload-1kg
    what: an unknown 1 kg payload in the gripper (config/scenarios/payload_blocks.yaml)
    args: [--scenario, config/scenarios/payload_blocks.yaml]
  - name: armature-4
    what: "the arm's armature of the old description, [4, 4, 4, 2] kg m^2, instead of the realistic world's"
    args: [--world-set, "actuators.arm.armature=[4, 4, 4, 2]"]
  - name: paper
    what: "config/presets/paper.yaml: Ipopt for both NMPCs capped at 10 iterations, the locomotion WBC, cpu_scale 1.56"
    args: [--preset, paper]
  - name: paper-riccati
    what: "the paper cell with the decomposition on our Riccati solver (the baseline stays on Ipopt: its only solver)"
    args: [--preset, paper, --var, nmpc_solver=]
