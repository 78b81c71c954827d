# tricept-unc design: which radii, when the joints limit the tilts? With the strokes alone bounding
# the workspace, the front runs to small platform radii (half of it below r = 40 mm); joints that
# allow 35 deg at the rods' ends and 25 deg at the central rod move it to larger ones (docs/design.md,
# "Joint limits"). Compare with the same spec on data/tricept-paper.yaml (no limits).
#   tricept-unc design examples/design/radii-under-joint-limits.yaml --out design-joints
base: tricept-joint-limits.yaml
parameters:
  machine.base_radius: [250, 420]          # R [mm]
  machine.platform_radius: [30, 200]       # r [mm]
constraints:
  min_side: 100                            # the largest cube within strokes and joint limits [mm]
  min_stroke_margin: 0.5                   # [mm]
objectives: [side, sqrt_lambda_max]
search: {screening: 96, population: 32, generations: 3, seed: 7}
