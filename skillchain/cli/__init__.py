"""The ``skillchain`` command line (typer): the app in :mod:`~skillchain.cli.app`, its commands
by what they act on.

Errors a user can cause (:class:`~skillchain.errors.SkillchainError`) print one line and exit
non-zero; ``--debug`` shows the traceback instead.
"""

from skillchain.cli import skill_commands, spec_commands, task_commands
from skillchain.cli.app import app, main, unwrap_help

unwrap_help()  # once every command is registered

__all__ = ["app", "main", "skill_commands", "spec_commands", "task_commands"]
