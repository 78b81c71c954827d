# The paper's Tricept (data/tricept-paper.yaml) with the tilt limits of its joints: universal joints
# that allow 35 deg at the rods' ends and 25 deg at the central rod's base (examples/design/radii-under-joint-limits.yaml).
machine:
  base_radius: 330.0          # R [mm]
  platform_radius: 140.0      # r [mm]
  rod_length: [568.0, 858.0]  # stroke limits of the driven rods [mm]
  tool: [0.0, 0.0, 0.0]       # q, reference point in the platform frame [mm]
  joint_angles: [0.0, 120.0, -120.0]  # rods A0, A1, A-1 about z [deg]
  joint_limits: {base: 35, platform: 35, central: 25}  # largest tilts of the joints [deg] (docs/config.md)
inputs:                       # U_x order: A0, A1, A-1, r, R
  rods:            {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.010, distribution: rectangular}
  base_radius:     {tolerance: 0.010, distribution: rectangular}
  # covariance: a 5x5 matrix [mm^2]; when given it replaces the tolerances
workspace:
  # The paper does not state its cube; this one reproduces all 12 values of its eq. (24)
  # with the base-matrix method (see docs/config.md, "The paper's cube", and docs/paper.md).
  cube: {center: [2.0, 0.0, 685.0], side: 158.6}   # [mm]
