name: x
terrain: flat
? [a]
: 1
