# The 3-DOF neck: 27 targets make one evaluation ~4 s here, so a smaller swarm than the
# paper's 20 particles (the paper's other settings are in default.yaml).
optimizer:
  particles: 10
  iterations: 60
  patience: 3
