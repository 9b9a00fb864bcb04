controller:
  kind: pid
