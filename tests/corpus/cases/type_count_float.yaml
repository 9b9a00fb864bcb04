prey:
  count: 3.5
