# Backward curriculum for the two-leg stool: episodes start at the second leg's insertion (the
# oracles play everything before it, from a cached bank of start states) and the start moves
# one leg-step earlier once the high level completes the rest in >= 80% of a 20-episode block.
type: backward
description: From the second leg's insertion back to the first leg's reach.
task: stool                 # tasks/stool.yaml
stages:                     # subtask ids an episode may start at, in task order
  - reach_leg0
  - reach_leg1
  - carry_leg1
  - insert_leg1             # the first stage trained
window: 20                  # episodes at the current stage per decision
threshold: 0.8              # success over a full window that moves the start earlier
window_kind: block
replay_fraction: 0.2        # share of episodes from later, mastered stages
regress_below: null
source: oracle              # who plays the subtasks before the start
bank_size: 30               # start states cached per stage
