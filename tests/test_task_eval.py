"""Per-subtask summaries: reached, succeeded, success when reached, cumulative (no MuJoCo)."""

from __future__ import annotations

import pytest

from skillchain.metrics import Attempt, Outcome, TaskEpisode, subtask_rows, summarise
from skillchain.report import subtask_table

AFTER = {"a": (), "b": ("a",), "c": ()}  # b needs a; c is independent


def _ep(a: bool, b: bool, c: bool, seed: int = 0) -> TaskEpisode:
    return TaskEpisode(seed=seed, done={"a": a, "b": b, "c": c})


def test_reached_follows_dependencies_and_cumulative_the_declaration_order() -> None:
    eps = [_ep(True, True, True), _ep(True, False, True), _ep(False, False, True), _ep(False, False, False)]
    rows = {r["id"]: r for r in subtask_rows(eps, AFTER)}
    assert rows["a"]["reached"] == 1.0 and rows["a"]["succeeded"] == 0.5
    assert rows["b"]["reached"] == 0.5 and rows["b"]["succeeded"] == 0.25
    assert rows["b"]["conditional"] == pytest.approx(0.5)
    assert rows["c"]["reached"] == 1.0 and rows["c"]["succeeded"] == 0.75
    assert [rows[k]["cumulative"] for k in "abc"] == [0.5, 0.25, 0.25]


def test_without_dependencies_reached_means_attempted() -> None:
    ep = TaskEpisode(
        seed=0, done={"a": True, "b": False, "c": False}, attempts=[Attempt("b", False, Outcome.TIMEOUT, 5)]
    )
    rows = {r["id"]: r for r in subtask_rows([ep])}
    assert rows["a"]["reached"] == 1.0  # done implies reached
    assert rows["b"]["reached"] == 1.0 and rows["b"]["conditional"] == 0.0
    assert rows["c"]["reached"] == 0.0 and rows["c"]["conditional"] == 0.0


def test_summary_and_markdown_table() -> None:
    res = summarise("toy", "oracle", [_ep(True, True, True, 1), _ep(True, False, True, 2)], AFTER)
    assert res.full_success_rate == res.chain_success == 0.5
    table = subtask_table(res)
    assert "| `b` | 100.0% | 50.0% | 50.0% | 50.0% |" in table
    assert "**full task**" in table and table.count("\n") == 2 + 3 + 1
