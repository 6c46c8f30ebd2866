"""Tasks built from a TaskSpec: the executors that run a skill graph, the task env and the
high-level env.

Importing this package registers every shipped task (``tasks/*.yaml``) with gymnasium twice:
the low-level task env, e.g. ``gym.make("skillchain/Kitchen-v0")``, and the high-level env whose
actions are subtasks, e.g. ``gym.make("skillchain/KitchenHL-v0")``.
"""

from skillchain.tasks.env import register_tasks
from skillchain.tasks.high_level import register_high_level

TASK_IDS = register_tasks()
HL_TASK_IDS = register_high_level()
