# A shortened run for the Stewart-Gough platform (mechanisms/stewart.yaml): one evaluation of its
# 3^6 = 729 targets takes about two minutes here, so the optimizer samples 2 per variable (the
# 64 corners of the box, where the legs' stroke is tightest) and a small swarm for its one
# parameter, spread over the whole of its bounds (the repair lies 15 mm or more from the initial
# 60 mm, where the default spread of ±5 mm keeps the swarm); `linkopt check` of the result judges
# all 729 targets with the defaults.
sampling:
  per_dimension: 2
optimizer:
  particles: 6
  iterations: 20
  patience: 2
  init_spread: 0.5
  workers: 2
  seed: 0
