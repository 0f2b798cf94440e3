mode: simulation
? [a, b]
: 1
processes: []
