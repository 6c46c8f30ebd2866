"""Writes ``docs/results.md``, the generated results page, from the skill cards and the
benchmarks' tables.

Run: ``.venv/bin/python -m benchmarks.readme_tables`` after a benchmark has rerun or a skill has
been shipped. It reads ``skills/library/*/card.json`` and the ``benchmarks/results/<name>.md``
that each benchmark writes beside its ``<name>.json``, runs nothing, and rewrites the whole page
(links made relative to ``docs/``). The page is not edited by hand. It also rewrites the
README's ablation block (between ``<!-- ablation -->`` markers): our furniture rows beside the
reference write-up's published numbers, from ``benchmarks/results/ablation.json``.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Sequence
from pathlib import Path

from benchmarks.common import RESULTS, md_table
from skillchain.paths import REPO
from skillchain.skills.library import Card, list_cards

PAGE = REPO / "docs" / "results.md"
README = REPO / "README.md"
BLOCK = re.compile(r"(<!-- ablation -->\n).*?(<!-- /ablation -->)", re.S)
"""The README's generated block: everything between the two markers is rewritten."""
COMMAND = "python -m benchmarks.readme_tables"
SECTIONS: tuple[tuple[str, str], ...] = (
    ("sim_throughput", "python -m benchmarks.sim_throughput"),
    ("faucet_scene", "python -m benchmarks.faucet_scene --workers 2"),
    ("controller_equivalence", "python -m benchmarks.controller_equivalence"),
    ("fast_control_success", "python -m benchmarks.fast_control_success"),
    ("train_speed", "python -m benchmarks.train_speed"),
    ("scaling", "python -m benchmarks.scaling"),
    ("vector_training", "python -m benchmarks.vector_training"),
    ("reach_learning_curve", "python -m benchmarks.reach_learning_curve"),
    ("skill_curves", "python -m benchmarks.skill_curves"),
    ("oracles", "python -m benchmarks.oracles"),
    ("skill_coverage", "python -m benchmarks.skill_coverage --workers 2"),
    ("skill_coverage_seed1", "python -m benchmarks.skill_coverage --seed 1 --workers 2"),
    ("skill_coverage_seed2", "python -m benchmarks.skill_coverage --seed 2 --workers 2"),
    ("carry_long", "python -m benchmarks.carry_long --workers 2"),
    ("hinge_yaw", "python -m benchmarks.hinge_yaw --episodes 20"),
    ("task_chains_oracle", "python -m benchmarks.task_chains --policy oracle"),
    ("task_chains_skills", "python -m benchmarks.task_chains --policy skills"),
    ("task_chains_oracle_no_params", "python -m benchmarks.task_chains --policy oracle --no-params"),
    ("task_chains_skills_no_params", "python -m benchmarks.task_chains --policy skills --no-params"),
    (
        "task_suite",
        "python -m benchmarks.task_suite --instances 50 --episodes 2 --suite-seeds 0 1 2",
    ),
    ("carry_crossing", "python -m benchmarks.carry_crossing"),
    ("high_level", "python -m benchmarks.high_level RUN [RUN ...]"),
    ("shipped_high_levels", "python -m benchmarks.shipped_high_levels"),
    ("goal_tasks", "python -m benchmarks.goal_tasks --workers 2"),
    ("ablation", "python -m benchmarks.ablation [--tasks TASK ...]"),
    ("backward_curriculum", "python -m benchmarks.backward_curriculum"),
    ("backward_goal", "python -m benchmarks.backward_goal"),
    ("alp_gmm_reach", "python -m benchmarks.alp_gmm_reach --workers 2"),
    ("alp_gmm_reach_height", "python -m benchmarks.alp_gmm_reach --experiment height"),
    ("reset_free", "python -m benchmarks.reset_free"),
)
"""The benchmark tables on the page, in order, with the command that remeasures each."""
ORDER = tuple(name for name, _ in SECTIONS)
SKILLS_TITLE = "Skill library (from `skills/library/*/card.json`)"
SKILLS_COMMAND = "skillchain train-skill SKILL --ship"

_LINK = re.compile(r"\]\((?!https?://|/|#)([^)\s]+)\)")
_FILE_SPAN = re.compile(r"`([\w.-]+\.(?:png|md|json))`")


def skills_table(cards: Sequence[Card]) -> str:
    """The skill library as a markdown section, from the cards."""
    rows = []
    for c in cards:
        h = c.held_out
        chain = f"{c.chain_start.success_rate:.1%}" if c.chain_start else "—"
        rows.append(
            [
                f"`{c.skill}`",
                f"{h.success_rate:.1%} ({h.ci95[0]:.1%}–{h.ci95[1]:.1%})",
                h.episodes,
                chain,
                f"{c.env_steps:,}",
                f"{c.wall_time_s / 60:.1f} min",
                c.algorithm,
            ]
        )
    return f"## {SKILLS_TITLE}\n\n" + md_table(
        [
            "skill",
            "held-out success (95% CI)",
            "episodes",
            "chain-start success",
            "env steps",
            "training wall time",
            "algorithm",
        ],
        rows,
    )


def relink(text: str, results: Path, prefix: str) -> str:
    """``text`` of ``results/<name>.md`` with its relative links, and the result files it names
    in backticks (``task_kitchen_oracle.png``), pointing at ``prefix`` + file."""
    text = _LINK.sub(lambda m: f"]({prefix}{m.group(1)})", text)

    def span(m: re.Match[str]) -> str:
        name = m.group(1)
        return f"[`{name}`]({prefix}{name})" if (results / name).exists() else m.group(0)

    return _FILE_SPAN.sub(span, text)


def _title(text: str, fallback: str) -> str:
    first = text.lstrip().splitlines()[0] if text.strip() else ""
    return first[3:].strip() if first.startswith("## ") else fallback


def render(results: Path = RESULTS, cards: Sequence[Card] | None = None, page: Path = PAGE) -> str:
    """The whole results page.

    Args:
        results: The folder of the benchmarks' ``<name>.md`` (and figures).
        cards: The skill library's cards (default: the shipped library's).
        page: Where the page will be written (links are made relative to its folder).
    """
    cards = list_cards() if cards is None else cards
    prefix = Path(os.path.relpath(results, page.parent)).as_posix() + "/"
    parts, index = [skills_table(cards)], [(SKILLS_TITLE, SKILLS_COMMAND)]
    for name, command in SECTIONS:
        md = results / f"{name}.md"
        if not md.exists():
            continue
        text = md.read_text()
        index.append((_title(text, name), f"{command}"))
        text = relink(text, results, prefix).rstrip() + "\n"
        figure = f"{name}.png"
        if (results / figure).exists() and figure not in text:
            text += f"\n![{name}]({prefix}{figure})\n"
        parts.append(text)
    rows = [[title, f"`{command}`"] for title, command in index]
    header = (
        "# Results\n\n"
        f"<!-- Generated by `{COMMAND}`: do not edit by hand. -->\n\n"
        f"This page is generated by `{COMMAND}` from the skill cards "
        "(`skills/library/*/card.json`) and the tables the benchmarks write "
        "(`benchmarks/results/*.md`, beside their `.json`). Do not edit it by hand: rerun the "
        "benchmark, then regenerate the page. Every table ends with the machine, the package "
        "versions and the date of its measurement.\n\n" + md_table(["section", "measured by"], rows)
    )
    return "\n".join([header, *parts])


def readme_block(results: Path = RESULTS) -> str:
    """The README's ablation block: our furniture rows beside the published ones (theirs, on
    their tasks), with the seeds each of ours has so far."""
    from benchmarks.ablation import beside_theirs

    path = results / "ablation.json"
    if not path.exists():
        return "The ablation has not been run yet (`python -m benchmarks.ablation`).\n"
    payload = json.loads(path.read_text())
    return (
        "Full-task success on our goal-only furniture tasks (mean over the seeds run so far, 100 "
        "held-out episodes each) · the reference write-up's published numbers on its own tasks "
        f"(theirs, not run here):\n\n{beside_theirs(payload)}\nThe whole table, with the kitchens, "
        "budgets and compute: [docs/results.md](docs/results.md#ablation-flat-vs-"
        "hierarchical-with-and-without-the-backward-curriculum).\n"
    )


def render_readme(text: str, results: Path = RESULTS) -> str:
    """``text`` (the README) with its ablation block regenerated (unchanged without markers)."""
    return BLOCK.sub(lambda m: m.group(1) + readme_block(results) + m.group(2), text)


def main() -> None:
    """Rewrites ``docs/results.md`` and the README's ablation block."""
    PAGE.parent.mkdir(parents=True, exist_ok=True)
    PAGE.write_text(render())
    print(f"wrote {PAGE.relative_to(REPO)}")
    README.write_text(render_readme(README.read_text()))
    print(f"wrote {README.relative_to(REPO)} (its ablation block)")


if __name__ == "__main__":
    main()
