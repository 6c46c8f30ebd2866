"""``docs/results.md`` is generated (``python -m benchmarks.readme_tables``): its links resolve
from ``docs/``, and the committed page matches what the cards and result tables give today."""

from __future__ import annotations

import re
from pathlib import Path

from benchmarks.readme_tables import PAGE, render

from .conftest import ROOT

_LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_links_point_from_the_page_to_the_results(tmp_path: Path) -> None:
    results, page = tmp_path / "benchmarks" / "results", tmp_path / "docs" / "results.md"
    results.mkdir(parents=True)
    (results / "oracles.md").write_text(
        "## Oracles\n\n| a |\n|---|\n| 1 |\n\nCurve: ![c](oracles.png); bars: `task_x.png`, `gone.png`.\n"
    )
    (results / "oracles.png").write_bytes(b"")
    (results / "task_x.png").write_bytes(b"")
    text = render(results, cards=[], page=page)
    assert "do not edit by hand" in text
    assert "## Oracles" in text and "## Skill library" in text
    assert "![c](../benchmarks/results/oracles.png)" in text
    assert "[`task_x.png`](../benchmarks/results/task_x.png)" in text
    assert "`gone.png`." in text  # no such file: left as it was


def test_committed_page_is_current_and_its_links_resolve() -> None:
    assert PAGE.exists() and PAGE.read_text() == render(), (
        "docs/results.md is out of date; regenerate it with: python -m benchmarks.readme_tables"
    )
    text = PAGE.read_text()
    targets = [t for t in _LINK.findall(text) if not t.startswith(("http://", "https://", "#"))]
    assert targets
    missing = [t for t in targets if not (PAGE.parent / t).resolve().is_relative_to(ROOT)]
    missing += [t for t in targets if not (PAGE.parent / t).exists()]
    assert not missing, missing


def test_the_readme_ablation_block_is_current() -> None:
    from benchmarks.readme_tables import README, render_readme

    text = README.read_text()
    assert "<!-- ablation -->" in text and "<!-- /ablation -->" in text
    assert text == render_readme(text), (
        "README.md's ablation block is out of date; regenerate it with: python -m benchmarks.readme_tables"
    )


def test_the_readme_block_is_rewritten_between_its_markers_only(tmp_path: Path) -> None:
    import json

    from benchmarks.ablation import PUBLISHED
    from benchmarks.readme_tables import render_readme

    seeds = [{"seed": 0, "full_success": 1.0}]
    row = {
        "task": "shelf_assembly_goal",
        "condition": "hl",
        "seeds": seeds,
        "summary": {"mean_full_success": 1.0},
    }
    (tmp_path / "ablation.json").write_text(json.dumps({"published": PUBLISHED, "rows": [row]}))
    text = "before\n<!-- ablation -->\nold\n<!-- /ablation -->\nafter\n"
    out = render_readme(text, tmp_path)
    assert out.startswith("before\n<!-- ablation -->\n") and out.endswith("<!-- /ablation -->\nafter\n")
    assert "old" not in out and "100% (1 seed) · 25%" in out
    assert render_readme("no markers\n", tmp_path) == "no markers\n"
