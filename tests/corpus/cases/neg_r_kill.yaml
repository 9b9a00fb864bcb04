prey:
  r_kill: -1.0
