# tricept-unc design: the paper's machine with springs (data/tricept-stiffness.yaml) on the paper's
# cube, where a larger machine costs more (0.01 a mm of either radius, in the tolerance cost's
# unit). How stiff can the tool point be made over the whole cube, for what cost, keeping the
# worst-case accuracy within 6.5 um and at least 18 N/um in every direction (docs/stiffness.md)?
#   tricept-unc design examples/design/stiffness-vs-cost.yaml --out design-stiffness
base: ../../data/tricept-stiffness.yaml
parameters:
  machine.base_radius: [280, 400]          # R [mm]
  machine.platform_radius: [100, 180]      # r [mm]
costs:
  machine.base_radius: 0.01
  machine.platform_radius: 0.01
constraints:
  cube: {center: [2, 0, 685], side: 158.6}
  min_stroke_margin: 1.0
  max_sqrt_lambda_max: 0.0065              # mm
  min_stiffness: 18.0                      # N/um: the smallest translational stiffness over the cube
objectives: [min_stiffness, cost]
search: {screening: 32, sampling: sobol, population: 16, generations: 4, seed: 1}
