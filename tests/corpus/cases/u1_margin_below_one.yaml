vehicle:
  u1_margin: 0.9
