# two merge keys in one mapping: plain YAML lets the later win without a word
fast: &fast {dt: 0.05}
slow: &slow {dt: 0.2}
sim:
  <<: *fast
  <<: *slow
