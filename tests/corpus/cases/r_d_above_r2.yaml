# detection beyond the ring: the whole swarm would panic
prey:
  r_d: 3.0
predators:
  r2: 2.5
