# The ideal world: every model off. Compute is free (the lockstep clock waits for every solve), sensing is exact,
# actuators are ideal apart from their torque clamp, friction is the scenario's one value. Reproduces the results
# measured before worlds existed bit for bit. config/worlds/README.md describes every key.
name: ideal
description: no compute latency, exact sensing, ideal actuators, the scenario's friction
