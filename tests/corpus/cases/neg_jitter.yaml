prey:
  start:
    jitter: -0.1
