# The benchmark variant of backward_table_assembly.yaml: a 20-episode window and 20 cached
# starts per stage, so that a one-hour comparison against no curriculum can move through the
# stages (benchmarks/backward_curriculum.py).
type: backward
description: Start at the last leg's insertion and work back to the first leg.
task: table_assembly        # tasks/table_assembly.yaml
stages:                     # subtask ids an episode may start at, in task order
  - reach_leg0
  - reach_leg1
  - reach_leg2
  - reach_leg3
  - grasp_leg3
  - lift_leg3
  - carry_leg3
  - insert_leg3             # the first stage trained
window: 20                  # episodes at the current stage per decision
threshold: 0.5              # half of a block moves the start on: the earlier the full task is reached, the sooner it is learnt
window_kind: block          # judge every 20 episodes (`sliding`: the last 50 after each)
replay_fraction: 0.2        # share of episodes from later, mastered stages (against forgetting)
regress_below: null         # never move the start later again
source: oracle              # who plays the subtasks before the start (`skills`: learned policies)
bank_size: 20               # start states stored per stage
