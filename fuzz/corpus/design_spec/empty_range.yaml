base: paper
parameters:
  machine.base_radius: [400, 280]
objectives: [side, stroke]
