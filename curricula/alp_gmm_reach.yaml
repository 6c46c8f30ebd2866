# ALP-GMM over reach's success radius: the teacher samples each episode's tolerance where
# success is changing fastest (Portelas et al. 2019). A tight radius is the hard end here; no
# reach parameter makes the task monotonically harder as it grows (targets higher above the
# cube lie closer to where the hand starts), and ALP-GMM does not need a direction anyway.
type: alp_gmm
description: Success radius of reach, from 5 cm (easy) down to 5 mm (precise).
skill: reach                # skill.* dimensions override this skill's params
params:                     # the task space; the teacher works in [0, 1] per dimension
  - {name: skill.tolerance, low: 0.005, high: 0.05}
fit_rate: 250               # episodes per mixture refit; the first 250 are uniform
random_fraction: 0.2        # share of uniform tasks after the bootstrap
k_min: 2                    # mixture sizes tried; the lowest AIC wins
k_max: 10
alp_min_history: 6          # episodes before learning progress is measured
reward: success             # teacher reward: episode success (or `return` with return_low/high)
