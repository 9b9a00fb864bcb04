# The scenario of the paper (Sec. V, Fig. 3) as modelled in MODEL.md §6:
# 6 predators in the fourth quadrant, 16 prey in the third, food at (6, 6).
sim:
  dt: 0.1
  t_max: 300.0
  mode: unicycle
controller:
  # The paper's law (eqs. 5, 6, 10) is `--set controller.kind=paper` away; see docs/model.md.
  kind: jiang-nijmeijer
prey:
  count: 16
  start: {center: [-6.0, -6.0], spacing: 0.8, cols: 4, jitter: 0.1}
predators:
  count: 6
  start: {center: [5.0, -6.0], spacing: 2.0, cols: 3, jitter: 0.1}
food:
  position: [6.0, 6.0]
