# Backward curriculum for the goal-only kitchen_faucet_goal. Its high level, trained from scratch
# (oracle actors, 5,500 decisions, two reward settings), never once reached the goal: the faucet
# is valid from the first decision and pays at once, and opened before the cup stands under the
# spout it empties onto the counter. The order the stages are played in comes from recorded
# successes: 20 episodes of the oracle chain on the ordered twin, tasks/kitchen_faucet.yaml (the
# same scene and subtask ids), in curricula/recorded/. The curriculum starts the high level late
# in that order and moves earlier; at every stage the high level picks every subtask itself.
# The window, threshold and bank are those of backward_kitchen_goal.yaml. The shipped high level
# is the model at decision 384 of its run (tasks/policies/kitchen_faucet_goal-maskable-ppo);
# trained on, it went back to opening the faucet first at the stage after the cabinet, five
# subtasks before the faucet at once (docs/tasks.md, the write-up's kitchen).
type: backward
description: Start late in the recorded order of the write-up's kitchen and move earlier.
task: kitchen_faucet_goal
order_from: curricula/recorded/kitchen_faucet-oracle-chain.json
agreement: 0.8
stage_at: object
window: 20
threshold: 0.5
window_kind: block
replay_fraction: 0.2
regress_below: null
source: oracle
bank_size: 20
