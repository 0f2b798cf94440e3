# Lying start on flat ground: the stand controller's test scenario (stand up, hold, optionally lie down).
name: stand_up
description: flat ground, friction 0.8, robot lying with the legs folded, arm in its carry configuration
duration_s: 20
terrain: flat
friction: 0.8
initial:
  pose: lying
