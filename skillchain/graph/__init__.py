"""Tasks: a scene and a DAG of skill subtasks, with typed success predicates."""

from skillchain.graph.graph import TaskGraph
from skillchain.graph.predicates import Predicate
from skillchain.graph.spec import SubtaskSpec, TaskSpec, load_task_spec

__all__ = ["Predicate", "SubtaskSpec", "TaskGraph", "TaskSpec", "load_task_spec"]
