machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858], tool: [1, -2, 30], joint_angles: [0, 110, -125]}
inputs:
  covariance: [[1e-5,5e-6,0,0,0],[5e-6,1e-5,0,0,0],[0,0,1e-5,0,0],[0,0,0,3e-5,0],[0,0,0,0,3e-5]]
workspace:
  cube: {center: [0, 0, 700], side: 100}
