# Backward curriculum for table_assembly: episodes start late in the task (the oracles play
# every earlier subtask) and the start moves one stage earlier once the learner succeeds in
# >= 80% of a 50-episode window. The stages are the last leg's five subtasks, then the start
# of each earlier leg, so the skills learnt on leg3 are reused on the other legs.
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
window: 50                  # episodes at the current stage per decision
threshold: 0.8              # success over a full window that moves the start earlier
window_kind: block          # judge every 50 episodes (`sliding`: the last 50 after each)
replay_fraction: 0.2        # share of episodes from later, mastered stages (against forgetting)
regress_below: null         # never move the start later again
source: oracle              # who plays the subtasks before the start (`skills`: learned policies)
bank_size: 100              # start states stored per stage, reused instead of replaying
