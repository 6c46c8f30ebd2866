"""Helpers shared by the benchmark scripts: where results go and what to record with them."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path
from typing import Any

from skillchain.versions import machine, package_versions

RESULTS = Path(__file__).resolve().parent / "results"


def write_results(name: str, payload: dict[str, Any], table: str) -> None:
    """Writes ``results/<name>.json`` (payload plus machine and versions) and ``results/<name>.md``."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    meta = {
        "benchmark": name,
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "machine": machine(),
        "versions": package_versions(),
    }
    (RESULTS / f"{name}.json").write_text(json.dumps({**meta, **payload}, indent=2) + "\n")
    m = meta["machine"]
    footer = (
        f"\n_Machine: {m['platform']}, {m['cpus']} CPUs; "
        + ", ".join(f"{k} {v}" for k, v in meta["versions"].items())
        + f"; {meta['date']}._\n"
    )
    (RESULTS / f"{name}.md").write_text(table.rstrip() + "\n" + footer)


def md_table(header: list[str], rows: list[list[Any]]) -> str:
    """A GitHub markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def plot_success_curves(series: list[tuple[str, list[dict[str, Any]]]], title: str, path: Path) -> None:
    """Validation success vs env steps, one line per ``(label, eval.jsonl rows)``, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    for label, curve in series:
        ax.plot([p["step"] for p in curve], [p["success_rate"] for p in curve], marker="o", ms=3, label=label)
    ax.set_xlabel("env steps")
    counts = sorted({int(p["episodes"]) for _, c in series for p in c if "episodes" in p})
    span = "-".join(str(n) for n in sorted({counts[0], counts[-1]})) if counts else ""
    ax.set_ylabel(f"validation success ({span} episodes)" if span else "validation success")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def plot_task_curves(
    series: list[tuple[str, list[dict[str, Any]], str | None]], title: str, path: Path
) -> None:
    """Validation full-task success vs learner low-level steps, one line per ``(label,
    eval.jsonl rows of a train-task run, colour or None)``, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    for label, rows, color in series:
        xs = [r["low_level_steps"] for r in rows]
        ax.plot(xs, [r["full_success"] for r in rows], color=color, marker="o", ms=3, alpha=0.8, label=label)
    ax.set_xlabel("low-level control steps (learner)")
    ax.set_ylabel("validation full-task success")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2 if len(series) > 4 else 1)
    ax.set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
