# tricept-unc design: the paper's machine on the paper's cube. Which radii and rod tolerance give
# the best worst-case accuracy for the least tolerance cost? (docs/design.md)
#   tricept-unc design examples/design/accuracy-vs-cost.yaml --out design-cost
base: paper                        # or a config file, relative to this spec
parameters:                        # dotted paths into the base config: [lower, upper]
  machine.base_radius: [280, 400]          # R [mm]
  machine.platform_radius: [100, 180]      # r [mm]
  inputs.rods.tolerance: [0.002, 0.010]    # half-width of the rods' rectangular error [mm]
constraints:
  cube: {center: [2, 0, 685], side: 158.6}   # must lie in the stroke; accuracy judged over it [mm]
  min_stroke_margin: 1.0                      # every rod keeps 1 mm from its stroke ends [mm]
objectives: [sqrt_lambda_max, tolerance_cost]
search: {screening: 128, sampling: sobol, population: 32, generations: 20, seed: 1}
