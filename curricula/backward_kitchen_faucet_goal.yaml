# Backward curriculum for the goal-only kitchen_faucet_goal. Its high level, trained from scratch
# (oracle actors, 5,500 decisions, two reward settings), never once reached the goal: the faucet
# is valid from the first decision and pays at once, and opened before the cup stands under the
# spout it empties onto the counter. The order the stages are played in comes from recorded
# successes: 20 episodes of the oracle chain on the ordered twin, tasks/kitchen_faucet.yaml (the
# same scene and subtask ids), in curricula/recorded/. The curriculum starts the high level late
# in that order and moves earlier; at every stage the high level picks every subtask itself.
# A stage at every subtask of that order (stage_at: subtask): with kitchen_goal's stage_at: object,
# the stage after "open the cabinet" asked for five subtasks before the faucet at once, and the
# high level, which had just learnt to open the faucet first from the cup on the counter, opened
# it first there too for 1,700 decisions (kitchen_faucet_goal-mppo-backward-s0). One subtask
# more per stage, it has one decision to learn at a time. The window, threshold and bank are
# those of backward_kitchen_goal.yaml.
type: backward
description: Start late in the recorded order of the write-up's kitchen and move earlier.
task: kitchen_faucet_goal
order_from: curricula/recorded/kitchen_faucet-oracle-chain.json
agreement: 0.8
stage_at: subtask
window: 20
threshold: 0.5
window_kind: block
replay_fraction: 0.2
regress_below: null
source: oracle
bank_size: 20
