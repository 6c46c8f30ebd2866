"""Curricula: ALP-GMM task sampling, the backward stage schedule, and their specs.

The classes here only decide (which task parameters, which start stage); env hooks and SB3
callbacks apply the decisions, so everything in this package runs without a simulator.
"""

from skillchain.curricula.alp_gmm import ALPGMMTeacher, FittedGMM, TaskSample, scale_return
from skillchain.curricula.backward import BackwardSchedule, StageEvent
from skillchain.curricula.spec import (
    AlpGmmSpec,
    BackwardSpec,
    CurriculumSpec,
    ResetFreeSpec,
    TaskParam,
    load_curriculum_spec,
)

__all__ = [
    "ALPGMMTeacher",
    "AlpGmmSpec",
    "BackwardSchedule",
    "BackwardSpec",
    "CurriculumSpec",
    "FittedGMM",
    "ResetFreeSpec",
    "StageEvent",
    "TaskParam",
    "TaskSample",
    "load_curriculum_spec",
    "scale_return",
]
