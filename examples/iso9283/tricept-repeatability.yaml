# The paper's machine (data/tricept-paper.yaml) with a repeatability: what changes from one move
# to the next. The inputs are fixed for a machine (its geometry as built); the repeatability
# inputs are drawn anew at every move (docs/config.md, "repeatability"): here each rod's
# measuring system repeats to 0.5 um (standard uncertainty: encoder interpolation, drive noise).
#   tricept-unc iso9283 -c examples/iso9283/tricept-repeatability.yaml --cube config
machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858]}
inputs:
  rods: {tolerance: 0.005, distribution: rectangular}
  platform_radius: {tolerance: 0.01, distribution: rectangular}
  base_radius: {tolerance: 0.01, distribution: rectangular}
repeatability:
  - {name: rod.A.offset, standard_uncertainty: 0.0005}
  - {name: rod.B.offset, standard_uncertainty: 0.0005}
  - {name: rod.C.offset, standard_uncertainty: 0.0005}
workspace:
  cube: {center: [2, 0, 685], side: 158.6}
