# Backward curriculum for the goal-only kitchen_goal (benchmarks/backward_goal.py): the file lists the
# subtasks in no meaningful order, so the order the subtasks before a stage are played in is
# read from the successes of the shipped high level's held-out evaluation (order_from), and
# the stages from that order (stage_at: object). The window, threshold and bank are those of
# backward_table_assembly_fast.yaml, so that a short run can move through the stages.
type: backward
description: Start late in the recorded order of kitchen_goal's successes and move earlier.
task: kitchen_goal
order_from: tasks/policies/kitchen_goal-maskable-ppo/final.json
agreement: 0.8
stage_at: object
window: 20
threshold: 0.5
window_kind: block
replay_fraction: 0.2
regress_below: null
source: oracle
bank_size: 20
