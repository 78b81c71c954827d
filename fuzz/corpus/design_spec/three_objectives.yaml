base: paper
parameters:
  machine.platform_radius: [100, 180]
  inputs.rods.tolerance: [0.002, 0.01]
constraints: {min_side: 100, max_u_z: 0.01, min_stroke_margin: 0}
objectives: [u_z, tolerance_cost, side]
search: {screening: 8, sampling: lhs, population: 8, generations: 1, seed: 3}
