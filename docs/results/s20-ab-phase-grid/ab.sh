#!/bin/bash
# A/B on the wall clock: the baseline with the phase-locked chain (HEAD's config) and on the grid
# (--follow-input=false for the Go2 driver, the estimator and the WBC), interleaved seed by seed.
source /tmp/envrc
cd /work/main
for s in $(seq 0 9); do
  build/bin/locomanip bench terrain --controller kinocentroidal --seeds $s:$((s+1)) --clock wall --world realistic --dds-domain-base 150 --no-plot --out out/s20-ab-phase
  build/bin/locomanip bench terrain --controller kinocentroidal --seeds $s:$((s+1)) --clock wall --world realistic --dds-domain-base 150 --no-plot --config /tmp/cfg-grid/config/sim.yaml --out out/s20-ab-grid
done
