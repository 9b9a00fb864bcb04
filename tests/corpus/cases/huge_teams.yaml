# valid, but no machine holds the N x P arrays: refused in one line
prey:
  count: 1000000
predators:
  count: 100000
