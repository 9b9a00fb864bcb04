# The story of the hunt over 100 seeds of the paper preset, in both modes (the same seeds
# in each): the ring's largest gap at every attack start, where the school is caught,
# where escapes leave, trap and re-chase times (summary.json's "story").
#   baitball sweep examples/sweeps/story.yaml --out out/sweeps/story --quiet
#   baitball report out/sweeps/story
description: the paper scenario's story, 100 seeds, both modes
base:
  preset: paper
grid:
  sim.mode: [unicycle, point-mass]
seeds: 100
root_seed: 0
common_seeds: true
