# the encircle radius inside the kill radius
prey:
  r_kill: 0.25
  r_d: 0.1
predators:
  r2: 0.2
