# The paper's conditions (Sambhus et al., Sec. IV-D and the issue "The paper's comparison"), as far as the stack
# can state them: `locomanip run --preset paper`, `locomanip bench terrain --preset paper`. Explicit --var and
# --world-set win over these. Format: config/presets/README.md.
name: paper
description: both NMPCs on Ipopt capped at 10 iterations, the 18-DoF locomotion WBC, latency on the paper's CPU
variables:                   # deployment variables (config/sim.yaml), as --var
  nmpc_solver: ipopt         # "solved using IPOPT" (Sec. IV); the baseline has no other solver
  nmpc_iterations: 10        # the paper's iteration cap
  wbc_model: locomotion      # Sec. III-C: the WBC on the floating-base locomotion model, the arm a known wrench
world_set:                   # keys of the world (config/worlds/README.md), as --world-set
  compute.cpu_scale: 1.56    # the paper's i9-12900F: its Ipopt median 13.5 ms / ours 8.65 ms (realistic.yaml)
