# The hunt's acceptance grid (docs/model.md §5.4, "The story over a grid of scenarios"):
# predators 3, 6, 10 x prey 16, 48, 100 x the food in each of the four quadrants, 8 to
# 12 m from the centre, the pod starting in the quadrant opposite the food and the
# school in the one beside it; 30 seeds a cell (the same seeds in every cell), both
# modes: 3 x 3 x 4 x 2 = 72 cells, 2,160 runs. Run by scripts/story.py, which prints
# each cell's figures against the acceptance and the table of docs/model.md:
#   python scripts/story.py --grid examples/sweeps/story-grid.yaml [--mode point-mass]
description: the hunt's story over counts and quadrants, 30 seeds a cell
base:
  preset: paper
  set:  # square start grids, whatever the counts
    prey.start.cols: null
    predators.start.cols: null
grid:
  sim.mode: [unicycle, point-mass]
  predators.count: [3, 6, 10]
  prey.count: [16, 48, 100]
# one scenario per quadrant of the food, each a set of overrides crossed with the grid
quadrants:
  NE:  # 8 m from the centre
    food.position: [5.657, 5.657]
    predators.start.center: [-6.0, -6.0]
    prey.start.center: [-5.5, 5.5]
  NW:  # 9.5 m
    food.position: [-6.718, 6.718]
    predators.start.center: [6.0, -6.0]
    prey.start.center: [-5.5, -5.5]
  SW:  # 11 m
    food.position: [-7.778, -7.778]
    predators.start.center: [6.0, 6.0]
    prey.start.center: [5.5, -5.5]
  SE:  # 12 m
    food.position: [8.485, -8.485]
    predators.start.center: [-6.0, 6.0]
    prey.start.center: [5.5, 5.5]
seeds: 30
