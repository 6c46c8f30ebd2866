"""Tasks built from a TaskSpec: the executors that run a skill graph, and the task env.

Importing this package registers every shipped task (``tasks/*.yaml``) with gymnasium, e.g.
``gym.make("skillchain/Kitchen-v0")``.
"""

from skillchain.tasks.env import register_tasks

TASK_IDS = register_tasks()
