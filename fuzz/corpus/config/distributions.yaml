machine:
  base_radius: 420
  platform_radius: 120
  rod_length: [600, 950]
inputs:
  rods: {tolerance: 0.006, distribution: normal, coverage_factor: 3}
  platform_radius: {standard_uncertainty: 0.004}
  base_radius: {tolerance: 0.01, distribution: u_shaped}
