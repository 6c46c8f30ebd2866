"""Reports: markdown and console tables, plots and videos of evaluation results.

Every table, plot and video the CLI, the trainers and the benchmarks produce is drawn here, from
the types of :mod:`skillchain.metrics` and plain eval-log rows. Nothing here runs a simulator.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.metrics import SkillEvalResult, TaskEvalResult

Colour = tuple[int, int, int]
"""An RGB colour."""


def subtask_table(res: TaskEvalResult) -> str:
    """A markdown table of :attr:`TaskEvalResult.subtasks` and the full task's success."""
    lines = [
        "| subtask | reached | succeeded | success when reached | cumulative |",
        "|---|---|---|---|---|",
    ]
    for r in res.subtasks:
        rates = " | ".join(f"{r[k]:.1%}" for k in ("reached", "succeeded", "conditional", "cumulative"))
        lines.append(f"| `{r['id']}` | {rates} |")
    lo, hi = res.chain_ci95
    lines.append(f"| **full task** | | {res.chain_success:.1%} (95% CI {lo:.1%}–{hi:.1%}) | | |")
    return "\n".join(lines) + "\n"


def subtask_console_table(res: TaskEvalResult, seed: int) -> Any:
    """A console table (``rich.table.Table``) of :attr:`TaskEvalResult.subtasks` and the full
    task's success, as ``skillchain evaluate`` prints it."""
    from rich.table import Table

    table = Table(title=f"{res.task} — {res.policy} ({res.episodes} episodes, seed {seed})")
    for col in ("subtask", "reached", "succeeded", "success when reached", "cumulative"):
        table.add_column(col, justify="left" if col == "subtask" else "right")
    for r in res.subtasks:
        rates = (f"{r[k]:.1%}" for k in ("reached", "succeeded", "conditional", "cumulative"))
        table.add_row(r["id"], *rates)
    lo, hi = res.chain_ci95
    table.add_row("full task", "", f"{res.chain_success:.1%}", f"95% CI {lo:.1%}–{hi:.1%}", "")
    return table


def skill_table(res: SkillEvalResult) -> Any:
    """A console table (``rich.table.Table``) of one skill evaluation."""
    from rich.table import Table

    t = Table(title=f"{res.skill} — {res.policy}")
    cols = ["episodes", "successes", "success", "95% CI", "failures", "mean length"]
    row = [str(res.episodes), str(res.successes), f"{res.success_rate:.1%}"]
    row += [f"{res.ci95[0]:.1%}–{res.ci95[1]:.1%}", str(res.failures), f"{res.mean_length:.1f}"]
    if res.predecessor_failures:
        cols.append("predecessor failures")
        row.append(str(res.predecessor_failures))
    if res.sim_unstable:
        cols.append("unstable simulation")
        row.append(str(res.sim_unstable))
    for col in cols:
        t.add_column(col, justify="right")
    t.add_row(*row)
    return t


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A GitHub markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Curve:
    """One line of a plot.

    Attributes:
        label: Legend entry.
        x: Abscissae.
        y: Ordinates.
        color: A matplotlib colour, or None for the next in the cycle.
    """

    label: str
    x: Sequence[float]
    y: Sequence[float]
    color: str | None = None


def plot_curves(curves: Sequence[Curve], path: Path, *, title: str, xlabel: str, ylabel: str) -> None:
    """Success-like curves (y in [0, 1]) against steps, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    for c in curves:
        ax.plot(c.x, c.y, color=c.color, marker="o", ms=3, alpha=0.85, label=c.label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    if curves:
        ax.legend(fontsize=7, ncol=2 if len(curves) > 4 else 1)
    ax.set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_task_run(rows: Sequence[dict[str, Any]], path: Path, title: str) -> None:
    """A ``train-task`` run's validation curve (its ``eval.jsonl`` rows): full-task success and
    the share of subtasks completed, against the learner's low-level control steps."""
    x = [r["low_level_steps"] for r in rows]
    n = max(1, len(rows[0]["subtasks"])) if rows else 1
    curves = [
        Curve("full task", x, [r["full_success"] for r in rows]),
        Curve("subtasks completed (share)", x, [r["mean_completed"] / n for r in rows]),
    ]
    plot_curves(curves, path, title=title, xlabel="low-level control steps", ylabel="validation episodes")


def plot_subtasks(results: Sequence[TaskEvalResult], path: Path) -> None:
    """A bar chart of per-subtask success (and the full chain) for one or more policies."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(results[0].subtask_success) + ["full chain"]
    width = 0.8 / len(results)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(ids)), 3.6))
    for k, r in enumerate(results):
        vals = [*r.subtask_success.values(), r.chain_success]
        ax.bar(np.arange(len(ids)) + k * width, vals, width, label=f"{r.policy} ({r.episodes} ep)")
    ax.set_xticks(np.arange(len(ids)) + width * (len(results) - 1) / 2, ids, rotation=30, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("episodes completed")
    ax.set_title(f"{results[0].task}: success per subtask")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def caption(frame: np.ndarray, lines: Sequence[str], colour: Colour = (255, 255, 255)) -> np.ndarray:
    """``frame`` with ``lines`` of text drawn in its top-left corner on a dark band."""
    from PIL import Image, ImageDraw, ImageFont

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image, "RGBA")
    size = max(12, frame.shape[0] // 24)
    font = ImageFont.load_default(size=size)
    band = int(size * 1.35 * len(lines) + size * 0.6)
    draw.rectangle((0, 0, frame.shape[1], band), fill=(0, 0, 0, 150))
    for k, text in enumerate(lines):
        draw.text((size // 2, size // 3 + k * size * 1.35), text, fill=colour, font=font)
    return np.asarray(image)


OUTCOME_COLOURS: dict[str, Colour] = {"success": (120, 230, 120)}
"""Caption colour of an attempt's outcome (any other outcome is drawn in red)."""


def outcome_colour(outcome: str) -> Colour:
    """Green for a success, red otherwise."""
    return OUTCOME_COLOURS.get(outcome, (240, 110, 100))


def write_video(path: Path, frames: Sequence[np.ndarray], fps: float) -> bool:
    """Writes RGB frames as an H.264 mp4.

    ffmpeg runs as a child process; a failed spawn (e.g. ENOMEM while forking a large training
    process) must not cost the evaluation it illustrates, so it is a warning, not an error.

    Returns:
        Whether the video was written.
    """
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        imageio.mimwrite(path, list(frames), fps=fps, codec="libx264", quality=7, macro_block_size=8)
    except OSError as exc:
        print(f"warning: no video written to {path}: {exc}", file=sys.stderr)
        return False
    return True
