"""The ``skillchain`` app: its typer objects, the options its commands share, and the entry
point that turns a user's error into one line.

Errors a user can cause (:class:`SkillchainError`) print one line and exit non-zero; ``--debug``
shows the traceback instead.
"""

from __future__ import annotations

import inspect
import shlex
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from typer._click.exceptions import NoArgsIsHelpError, UsageError  # typer 0.29 vendors click

from skillchain.errors import SkillchainError


class ControllerChoice(StrEnum):
    """``--controller-impl``: who computes the arm's control (``SceneSpec.controller_impl``)."""

    fast = "fast"
    robosuite = "robosuite"


WorkersOption = Annotated[
    int, typer.Option(min=1, help="Parallel workers (Ray, one CPU each); 1 runs in this process.")
]
AddressOption = Annotated[
    str | None,
    typer.Option(help="Ray cluster to run the workers on (host:port or 'auto'; default RAY_ADDRESS)."),
]


ProgressOption = Annotated[bool, typer.Option(help="Show a progress bar.")]
ForceOption = Annotated[
    bool, typer.Option("--force", help="Take over the run folder's lock left by another host.")
]


def parallel_of(workers: int, address: str | None, log_dir: Path | None = None) -> Any:
    """The :class:`~skillchain.parallel.Parallel` of ``--workers`` and ``--address``."""
    from skillchain.parallel import Parallel

    return Parallel(workers, address, log_dir).check()


app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Long-horizon robot manipulation by skill chaining.",
)
skills_app = typer.Typer(no_args_is_help=True, help="The skill library.")
app.add_typer(skills_app, name="skills")
out = Console(markup=False, highlight=False)


@app.callback()
def _main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks of errors.")] = False,
) -> None:
    """Long-horizon robot manipulation by skill chaining."""
    # --debug is read by main() before the app runs (it decides how errors are shown).


def command_line() -> str:
    """This invocation as a shell command (recorded in run folders and cards)."""
    # The console script, or ``python -m skillchain``; anything else (an in-process test runner)
    # has no command line of ours.
    if not sys.argv[0].endswith(("skillchain", "skillchain/__main__.py")):
        return "skillchain (in-process)"
    return shlex.join(["skillchain", *sys.argv[1:]])


def _unwrapped(doc: str | None) -> str | None:
    """A docstring as help text: each paragraph one line (typer keeps a docstring's line breaks
    past its first paragraph, so the terminal would show the source's wrapping)."""
    if doc is None:
        return None
    return "\n\n".join(" ".join(p.split()) for p in inspect.cleandoc(doc).split("\n\n"))


def unwrap_help() -> None:
    """Gives every registered command without a help text its docstring, unwrapped."""
    for typer_app in (app, skills_app):
        for command in typer_app.registered_commands:
            if command.help is None and command.callback is not None:
                command.help = _unwrapped(command.callback.__doc__)


def _fail(message: str, code: int) -> NoReturn:
    Console(stderr=True).print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    sys.exit(code)


def main() -> None:
    """Entry point: runs the app and turns user errors (bad options included) into one-line
    messages with exit code 2 (1 for a missing or damaged saved file)."""
    debug = "--debug" in sys.argv
    try:
        code = app(standalone_mode=False)
    except NoArgsIsHelpError as exc:  # a bare command: its help, as without standalone mode
        print(exc.ctx.get_help() if exc.ctx is not None else exc.format_message(), file=sys.stderr)
        sys.exit(2)
    except UsageError as exc:  # an unknown option, a bad value, a missing argument
        command = exc.ctx.command_path if exc.ctx is not None else "skillchain"
        _fail(f"{exc.format_message()} (see: {command} --help)", 2)
    except typer.Abort:
        _fail("interrupted", 130)
    except SkillchainError as exc:
        if debug:
            raise
        _fail(str(exc), exc.exit_code)
    sys.exit(code if isinstance(code, int) else 0)
