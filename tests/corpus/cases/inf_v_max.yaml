predators:
  v_max: .inf
