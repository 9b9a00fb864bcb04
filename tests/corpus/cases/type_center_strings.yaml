prey:
  start:
    center: [a, b]
