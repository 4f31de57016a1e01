# A shortened run for the Stewart-Gough platform (mechanisms/stewart.yaml): one evaluation of its
# 3^6 = 729 targets takes 83 s on a quiet core here, so the optimizer samples 2 per variable (the
# 64 corners of the box, where the legs' stroke is tightest) and a small swarm for its one
# parameter, spread over the whole of its bounds (the repair lies 15 mm or more from the initial
# 60 mm, where the default spread of ±5 mm keeps the swarm); `linkopt check` of the result judges
# all 729 targets with the defaults. The file's tolerance is judged on 2 perturbed copies per
# candidate and certified on 50 (each a 64-corner check, 20 s here), without a margin search:
# the paper's 200 copies of a 729-target check would take about 3 h on 2 cores.
sampling:
  per_dimension: 2
optimizer:
  particles: 6
  iterations: 20
  patience: 2
  init_spread: 0.5
  workers: 2
  seed: 0
robustness:
  copies: 2
  trials: 50
  margin_steps: 0
