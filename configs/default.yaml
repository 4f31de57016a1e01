# linkopt run configuration: the paper's values (Maloisel et al. 2021, §IV-V, App. A-B).
# A mechanism file's `config:` block overrides these; command-line flags override both.
sampling:
  per_dimension: 3          # targets: k points per end-effector variable (k^d in all)
  alpha_factor: 2.0         # alpha_minus = alpha_factor x f_sing(rest), unless singularity.alpha_minus is set
  alpha_plus_ratio: 1.4286  # alpha_plus = alpha_plus_ratio x alpha_minus (10/7)
  r1_weight: 1.0            # adversarial regularizers R1 and R2 (eq. 5)
  r2_weight: 1.0
  barrier: {m: 0.1, M: 5.0, epsilon: 0.03}   # eq. 10; epsilon is a fraction of each range
optimizer:
  particles: 20
  iterations: 100
  inertia: [0.9, 0.4]       # decreasing linearly over inertia_iterations
  inertia_iterations: 100
  c1: 2.0
  c2: 2.0
  learning_rate: 1.0
  gradient_probability: 0.5 # chance that a particle takes a partial-gradient step
  regularizer: 1.0          # weight of 1/2 |p - p0|^2 (p scaled by each parameter's bounds)
  seed: 0
  workers: 0                # 0: one worker per core
  # linkopt's own additions:
  patience: 5               # stop once the best design passes and has not improved for this many iterations
  tolerance: 1.0e-3         # "improved": the best objective fell by more than this fraction (or began to pass)
  gradient_step: 0.05       # cap on a partial-gradient step, as a fraction of each parameter's bounds
  init_spread: 0.1          # the swarm starts within ± this fraction of each parameter's bounds around the design
# the certificate of a file's fabrication tolerance (linkopt check --tolerance; optimize on a file with tolerance:)
robustness:
  trials: 200               # perturbed copies judged like check judges a design
  required: 0.95            # the pass rate a design needs
  seed: 0                   # the copies' random directions (copy i from (seed, i))
  margin_steps: 3           # bisection steps of the tolerance margin (0: no margin)
  copies: 4                 # optimize: perturbed copies in the robust objective (0: nominal only)
  inflate: 1.5              # optimize: those copies are off by up to inflate x the file's tolerance
