prey:
  start:
    centre: [0.0, 0.0]
