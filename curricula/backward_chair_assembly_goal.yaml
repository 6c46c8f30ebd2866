# Backward curriculum for the goal-only chair_assembly_goal (benchmarks/ablation.py): the file lists
# the subtasks in no meaningful order, so the order the subtasks before a stage are played in is
# read from 20 oracle-chain successes of the ordered twin, tasks/chair_assembly.yaml (the same
# scene and subtask ids), in curricula/recorded/, and the stages from that order (stage_at:
# object). The window, threshold and bank are those of backward_table_assembly_goal.yaml.
type: backward
description: Start late in the recorded order of the chair's assembly and move earlier.
task: chair_assembly_goal
order_from: curricula/recorded/chair_assembly-oracle-chain.json
agreement: 0.8
stage_at: object
window: 20
threshold: 0.5
window_kind: block
replay_fraction: 0.2
regress_below: null
source: oracle
bank_size: 20
