# tricept-unc design: the trade-off between workspace and accuracy. The larger the largest
# inscribed cube, the worse the worst sqrt(lambda_max) over it; which geometries are on the front?
#   tricept-unc design examples/design/workspace-vs-accuracy.yaml --out design-ws      (1025 designs, 37 s on 2 cores)
#   mpirun -np 3 tricept-unc design examples/design/workspace-vs-accuracy.yaml --out design-ws
base: ../../data/tricept-paper.yaml
parameters:
  machine.base_radius: [250, 420]          # R [mm]
  machine.platform_radius: [80, 200]       # r [mm]
  machine.rod_length.min: [500, 650]       # shortest rod [mm]
  machine.stroke: [200, 400]               # rod_length max = min + stroke [mm]
constraints:
  min_side: 100                            # the largest cube at least 100 mm [mm]
  max_sqrt_lambda_max: 12 um               # worst sqrt(lambda_max) over it at most 12 um
  min_stroke_margin: 0.5                   # [mm]
objectives: [side, sqrt_lambda_max, stroke]
search: {screening: 256, population: 64, generations: 12, seed: 7}
