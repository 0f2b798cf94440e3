#!/bin/bash
# Issue #17 point 3: end-effector pushes of 2.5, 5, 7.5, 10 N·s at arm armature x0.25, x1, x2.5 (controllers keep
# the nominal model), both controllers: a grid instead of a bisection, which assumes monotonic survival.
S=/tmp/snap-d246c38
for sc in 0.25 1 2.5; do
  a=$(python3 -c "s=$sc; print('[' + ','.join('%g'%(v*s) for v in (0.02,0.02,0.02,0.005)) + ']')")
  $S/bin/locomanip bench robustness /tmp/s18-ee-grid/ee_push_{25,50,75,100}.yaml --controller both --jobs 2 \
    --world realistic --config $S/config/sim.yaml --dds-domains 201:211 \
    --world-set "actuators.arm.armature=$a" --world-set "actuators.arm.model_armature=[0.02,0.02,0.02,0.005]" \
    --out /work/main/out/s18-ee-grid-x$sc --resume
done
