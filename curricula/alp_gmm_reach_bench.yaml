# The benchmark variant of alp_gmm_reach.yaml (benchmarks/alp_gmm_reach.py): a wider, tighter
# tolerance range and refits every 40 episodes, so that a short run (a few hundred episodes)
# leaves the bootstrap. `random_fraction: 1.0` turns the same spec into uniform sampling.
type: alp_gmm
description: Success radius of reach, from 3 cm down to 3 mm.
skill: reach
params:
  - {name: skill.tolerance, low: 0.003, high: 0.03}
fit_rate: 40                # episodes per refit (also the uniform bootstrap)
random_fraction: 0.2
k_min: 2
k_max: 5
alp_min_history: 6
reward: success
