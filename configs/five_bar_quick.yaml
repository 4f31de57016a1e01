# A shortened run for the five-bar (CI and a first try): fewer particles, stop
# as soon as the best design passes and one more iteration does not improve it.
# The paper's settings are in default.yaml.
optimizer:
  particles: 8
  iterations: 12
  patience: 1
  workers: 2
  # the run converges for most seeds (5 of seeds 0-7 in 12 iterations); this one is checked in CI
  seed: 1
