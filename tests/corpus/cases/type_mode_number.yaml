sim:
  mode: 7
