# A shortened run for the delta (mechanisms/delta.yaml): fewer particles and iterations than the
# paper's settings (default.yaml), the same 27 targets (3 per variable) and the file's box
# unchanged; stop once the best design passes and two more iterations do not improve it.
optimizer:
  particles: 10
  iterations: 30
  patience: 2
  workers: 2
  seed: 0
