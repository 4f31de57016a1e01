# A shortened run for the five-bar (CI and a first try): fewer particles, stop
# as soon as the best design passes and one more iteration does not improve it.
# The paper's settings are in default.yaml.
optimizer:
  particles: 8
  iterations: 12
  patience: 1
  workers: 2
  # every one of seeds 0-7 passes, in 4-9 iterations (passing designs ranked first); CI runs this one
  seed: 1
# the five-bar's tolerance (±0.25 mm): the plain objective (its optimum is far inside it: 200 of 200
# copies pass), certified on 40 copies without the margin search
robustness: {trials: 40, margin_steps: 0, copies: 0}
