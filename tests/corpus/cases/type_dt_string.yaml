sim:
  dt: fast
