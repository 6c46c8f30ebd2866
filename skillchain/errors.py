"""Typed exceptions raised by skillchain.

Every error a user can cause derives from :class:`SkillchainError`; the CLI prints such errors as
one line and exits non-zero, while anything else is a bug and keeps its traceback.
"""

from __future__ import annotations


class SkillchainError(Exception):
    """Base class of every error that a user's input or files can cause."""

    exit_code: int = 1


class SpecError(SkillchainError):
    """A spec file (skill, task, curriculum YAML) is malformed or inconsistent."""

    exit_code = 2


class UnknownNameError(SkillchainError, KeyError):
    """A name (skill, object, predicate, …) is not registered."""

    exit_code = 2

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class CheckpointError(SkillchainError):
    """A checkpoint or trained policy is missing, corrupt, or incompatible with its spec."""


class SimulationError(SkillchainError):
    """The simulator could not be built or stepped as asked."""


class CrowdedPlacementError(SimulationError):
    """A reset found no free spot for an object in its placement ranges.

    Attributes:
        object: The object's name.
    """

    def __init__(self, message: str, object: str) -> None:
        super().__init__(message)
        self.object = object


class CurriculumError(SkillchainError):
    """A curriculum or teacher was built or fed inconsistently (bad bounds, task or reward)."""


class UsageError(SkillchainError, ValueError):
    """An env or function was called against its contract (``step`` before ``reset``, reset
    options of the wrong kind, an action out of range)."""


class RunInUseError(CheckpointError):
    """Another process writes in the run folder (its ``run.lock``)."""
