"""The skill coverage benchmark's bookkeeping: kinds by size, and success per kind and cell."""

from __future__ import annotations

from benchmarks.skill_coverage import Drawn, kind, summarise
from skillchain.sim.spec import ObjectSpec


def _obj(type_: str, size: tuple[float, ...]) -> ObjectSpec:
    return ObjectSpec(name="o", type=type_, size=size)  # type: ignore[arg-type]


def test_a_type_that_serves_twice_is_told_apart_by_size() -> None:
    assert kind(_obj("box", (0.05, 0.05, 0.008)), "to") == "pad"
    assert kind(_obj("box", (0.04, 0.04, 0.02)), "on") == "block"
    assert kind(_obj("box", (0.02, 0.02, 0.02)), "object") == "box"
    assert kind(_obj("cylinder", (0.015, 0.07)), "object") == "leg"
    assert kind(_obj("cylinder", (0.03, 0.04)), "object") == "cylinder"
    assert kind(_obj("bowl", (0.08, 0.03)), "to") == "bowl"


def test_summary_splits_the_total_by_kind_and_by_cell() -> None:
    episodes = [
        Drawn(True, {"object": "box", "to": "pad"}, {"object": [-0.19, -0.24], "to": [0.1, 0.2]}),
        Drawn(False, {"object": "box", "to": "pad"}, {"object": [-0.19, -0.24], "to": [0.1, 0.2]}),
        Drawn(True, {"object": "leg", "to": "bowl"}, {"object": [0.14, 0.24], "to": [0.5, 0.0]}),
    ]
    s = summarise("carry", episodes)
    assert (s["episodes"], s["successes"]) == (3, 2)
    assert s["by_kind"]["object: box / to: pad"]["success_rate"] == 0.5
    assert s["by_kind"]["object: leg / to: bowl"]["successes"] == 1
    obj = s["grid"]["object"]
    assert obj[0][0] == [1, 2]  # both box episodes in the corner cell nearest the robot, y -0.25
    assert obj[3][4] == [1, 1]
    assert sum(c[1] for row in s["grid"]["to"] for c in row) == 2  # x 0.5 is off the area
