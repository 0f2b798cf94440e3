# Flat ground, standing start: the default world of `locomanip run`. Schema: tools/sim/README.md.
name: flat
description: flat ground, friction 0.8, robot standing in the nominal stance with the arm in its carry configuration
duration_s: 20
terrain: flat
friction: 0.8
initial:
  pose: standing
