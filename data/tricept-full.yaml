# The paper's Tricept (Table 1) with the full geometric error model of its section 3, items a-g,
# a 100 mm tool and a thermal term. Lengths in mm, temperatures in K, scales dimensionless.
# The tolerances are realistic values for a machine of this size (docs/config.md, "The full error model").
machine:
  # Joints as coordinates (any positions: on circles or not, coplanar or not), rods A, B, C.
  # These are the paper's: R = 330 mm, r = 140 mm at 0, +120, -120 deg.
  base_joints:                # b_i in the fixed frame [mm]
    - [330.0, 0.0, 0.0]
    - [-165.0, 285.788383248865, 0.0]
    - [-165.0, -285.788383248865, 0.0]
  platform_joints:            # p_i in the platform frame [mm]
    - [140.0, 0.0, 0.0]
    - [-70.0, 121.243556529821, 0.0]
    - [-70.0, -121.243556529821, 0.0]
  rod_length: [568.0, 858.0]  # stroke limits of the driven rods [mm]
  tool: [0.0, 0.0, 100.0]     # q: a 100 mm tool along the central rod [mm]
inputs:
  # Items a, b: fixed-platform joints, radial and tangential position and height.
  - {name: base.A.radial,         tolerance: 0.010, distribution: rectangular}
  - {name: base.A.tangential,     tolerance: 0.010, distribution: rectangular}
  - {name: base.A.z,              tolerance: 0.020, distribution: rectangular}
  - {name: base.B.radial,         tolerance: 0.010, distribution: rectangular}
  - {name: base.B.tangential,     tolerance: 0.010, distribution: rectangular}
  - {name: base.B.z,              tolerance: 0.020, distribution: rectangular}
  - {name: base.C.radial,         tolerance: 0.010, distribution: rectangular}
  - {name: base.C.tangential,     tolerance: 0.010, distribution: rectangular}
  - {name: base.C.z,              tolerance: 0.020, distribution: rectangular}
  # Items c, d: moving-platform joints (a smaller part, machined in one set-up).
  - {name: platform.A.radial,     tolerance: 0.005, distribution: rectangular}
  - {name: platform.A.tangential, tolerance: 0.005, distribution: rectangular}
  - {name: platform.A.z,          tolerance: 0.010, distribution: rectangular}
  - {name: platform.B.radial,     tolerance: 0.005, distribution: rectangular}
  - {name: platform.B.tangential, tolerance: 0.005, distribution: rectangular}
  - {name: platform.B.z,          tolerance: 0.010, distribution: rectangular}
  - {name: platform.C.radial,     tolerance: 0.005, distribution: rectangular}
  - {name: platform.C.tangential, tolerance: 0.005, distribution: rectangular}
  - {name: platform.C.z,          tolerance: 0.010, distribution: rectangular}
  # Item e: the central rod's passive joint, and the platform frame's offset along the rod
  # (absorbed by z: its sensitivity is zero, listed so the budget shows it).
  - {name: central_joint.x,       tolerance: 0.010, distribution: rectangular}
  - {name: central_joint.y,       tolerance: 0.010, distribution: rectangular}
  - {name: central_joint.z,       tolerance: 0.010, distribution: rectangular}
  - {name: central_rod.offset,    tolerance: 0.050, distribution: rectangular}
  # Item f: the tool vector, from a tool presetter (expanded uncertainty 4 um, k = 2).
  - {name: tool.x,                tolerance: 0.004, distribution: normal, coverage_factor: 2}
  - {name: tool.y,                tolerance: 0.004, distribution: normal, coverage_factor: 2}
  - {name: tool.z,                tolerance: 0.004, distribution: normal, coverage_factor: 2}
  # Item g: rod lengths, zero offset (Table 1's 0.005 mm) and lead error of the ball screws.
  - {name: rod.A.offset,          tolerance: 0.005, distribution: rectangular}
  - {name: rod.B.offset,          tolerance: 0.005, distribution: rectangular}
  - {name: rod.C.offset,          tolerance: 0.005, distribution: rectangular}
  - {name: rod.A.scale,           standard_uncertainty: 1.0e-5}
  - {name: rod.B.scale,           standard_uncertainty: 1.0e-5}
  - {name: rod.C.scale,           standard_uncertainty: 1.0e-5}
  # Thermal dilatation: the shop within +-1 K of the calibration temperature; steel rods and
  # base, an aluminium platform. One input moves every length together (fully correlated).
  - name: thermal.shop
    tolerance: 1.0
    distribution: rectangular
    expansion: {rods: 11.5e-6, base: 11.5e-6, platform: 23.0e-6, tool: 11.5e-6}   # [1/K]
correlations:
  # The three ball screws come from one batch: their lead errors are correlated.
  - {inputs: [rod.A.scale, rod.B.scale, rod.C.scale], coefficient: 0.5}
  # The presetter's x and y readings share a reference: a covariance block [mm^2].
  - inputs: [tool.x, tool.y]
    covariance: [[4.0e-6, 1.0e-6], [1.0e-6, 4.0e-6]]
workspace:
  # The paper's cube, moved up by the tool length, so the rods sweep the same lengths.
  cube: {center: [2.0, 0.0, 785.0], side: 158.6}   # [mm]
