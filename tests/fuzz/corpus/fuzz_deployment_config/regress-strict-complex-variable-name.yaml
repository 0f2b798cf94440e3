variables:
  ? [x]
  : 1
mode: simulation
processes: []
