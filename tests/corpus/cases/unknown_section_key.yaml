sim:
  dtt: 0.1
