sim:
  dt: .nan
