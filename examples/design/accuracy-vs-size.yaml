# tricept-unc design: the paper's machine on the paper's cube, where a larger machine costs more.
# Which radii and rod tolerance give the best worst-case accuracy for the least cost, when every
# mm of base radius costs 0.01 (a 100 mm wider base costs what one input at its base tolerance
# does)? Without `costs` the front prefers large machines: size is free (docs/design.md).
#   tricept-unc design examples/design/accuracy-vs-size.yaml --out design-size --color-by machine.base_radius
base: paper
parameters:
  machine.base_radius: [280, 400]          # R [mm]
  machine.platform_radius: [100, 180]      # r [mm]
  inputs.rods.tolerance: [0.002, 0.010]    # half-width of the rods' rectangular error [mm]
costs:
  machine.base_radius: 0.01                # per mm of R, in the tolerance cost's unit
constraints:
  cube: {center: [2, 0, 685], side: 158.6}
  min_stroke_margin: 1.0
objectives: [sqrt_lambda_max, cost]
search: {screening: 128, sampling: sobol, population: 32, generations: 20, seed: 1}
