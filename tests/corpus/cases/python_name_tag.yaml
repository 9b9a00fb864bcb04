sim:
  dt: !!python/name:os.system
