# Backward curriculum for the kitchen chain (8 subtasks): start at place_cup with the oracles
# playing everything before it, and move the start earlier as each stage is mastered. A
# sliding window reacts sooner; a collapse below 20% moves the start back one stage
# (Salimans & Chen 2018).
type: backward
description: From placing the cup back to opening the drawer.
task: kitchen               # tasks/kitchen.yaml; stages default to every subtask in order
window: 50                  # last 50 episodes at the current stage
threshold: 0.8              # move the start one subtask earlier at >= 80% success
window_kind: sliding        # judge after every episode once 50 are in
replay_fraction: 0.2        # share of episodes from later, mastered subtasks
regress_below: 0.2          # a full window under 20% moves the start one subtask later
source: oracle              # pour has no shipped policy yet, so oracles play the prefix
bank_size: 100              # start states stored per subtask
