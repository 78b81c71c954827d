# The paper's Tricept (data/tricept-paper.yaml: Kurekova et al., "Positioning uncertainty of the
# Tricept type parallel kinematic structure", Acta IMEKO 4(4), 2015, Table 1 and eq. 23) with the
# springs and loads of docs/stiffness.md. Lengths in mm, angles in degrees.
machine:
  base_radius: 330.0          # R [mm]
  platform_radius: 140.0      # r [mm]
  rod_length: [568.0, 858.0]  # stroke limits of the driven rods [mm]
  tool: [0.0, 0.0, 0.0]       # q, reference point in the platform frame [mm]
  joint_angles: [0.0, 120.0, -120.0]  # rods A0, A1, A-1 about z [deg]
inputs:                       # U_x order: A0, A1, A-1, r, R
  rods:            {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.010, distribution: rectangular}
  base_radius:     {tolerance: 0.010, distribution: rectangular}
  # covariance: a 5x5 matrix [mm^2]; when given it replaces the tolerances
workspace:
  # The paper does not state its cube; this one reproduces all 12 values of its eq. (24)
  # with the base-matrix method (see docs/config.md, "The paper's cube", and docs/paper.md).
  cube: {center: [2.0, 0.0, 685.0], side: 158.6}   # [mm]
# The springs (issue 53's example): each driven rod a drive (screw, nut, bearings, motor) of
# 150 N/um in series with a steel tube of 864 mm^2; the central tube steel, I = 2.7e7 mm^4,
# J = 5.4e7 mm^4. A value may be a number or {value, tolerance, distribution} /
# {value, standard_uncertainty}: then it is an input of the deflection's uncertainty.
stiffness:
  rods: {drive: {value: 150.0, tolerance: 15.0, distribution: rectangular}, E: 210000, A: 864.0}  # N/um; N/mm^2; mm^2
  central: {E: 210000, G: 81000, I: 2.7e7, J: 5.4e7}                                         # N/mm^2; N/mm^2; mm^4; mm^4
# The loads: a 150 kg spindle 200 mm below the platform's origin, and 1 kN of cutting force
# across the central rod at the tool point, known to 5 %.
loads:
  gravity: [0, 0, -9.81]                                       # m/s^2, base frame
  masses: [{mass: {value: 150, standard_uncertainty: 2}, at: [0, 0, -200]}]  # kg; platform frame [mm]
  force: {value: [1000, 0, 0], standard_uncertainty: 50}       # N at the tool point
