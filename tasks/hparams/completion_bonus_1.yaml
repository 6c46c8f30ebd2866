# MaskablePPO hyperparameters for the oracle-actor warm start of a goal task's high level
# (`skillchain train-task … --actors oracle --hparams tasks/hparams/completion_bonus_1.yaml`):
# a completion bonus of 1 instead of the default (the number of subtasks) for a task with a goal.
completion_bonus: 1.0
