prey:
  count: 0
