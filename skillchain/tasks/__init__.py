"""Tasks built from a TaskSpec: the executors that run a skill graph (and, later, the task env)."""
