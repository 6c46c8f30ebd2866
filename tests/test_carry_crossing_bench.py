"""The carry-crossing benchmark's variants: mirrored placements, the rule switched off (no MuJoCo)."""

from __future__ import annotations

from pathlib import Path

from benchmarks.carry_crossing import VARIANTS, write_variant
from skillchain.graph.spec import load_task_spec
from skillchain.yamlio import read_yaml


def test_variants_mirror_every_placement_and_switch_the_rule_off_on_carries_only(tmp_path: Path) -> None:
    for name, shipped in VARIANTS.items():
        original = {o.name: o for o in load_task_spec(Path(shipped)).scene.objects}
        on = load_task_spec(write_variant(name, True, tmp_path))  # a valid task file
        off = load_task_spec(write_variant(name, False, tmp_path))
        for obj in on.scene.objects:
            before, after = original[obj.name].placement, obj.placement
            assert before is not None and after is not None
            assert after.y == (-before.y[1], -before.y[0])  # (0, 0) for a part placed inside another
        for a, b in zip(on.subtasks, off.subtasks, strict=True):
            assert a.id == b.id and a.bind == b.bind  # the file's order and sockets kept
            assert b.parsed_params().model_dump().get("rise_over_parts", True) is (b.skill != "carry")
            assert a.parsed_params().model_dump().get("rise_over_parts", True) is True
        assert read_yaml(write_variant(name, False, tmp_path))[0]["subtasks"][0]["bind"]  # `on:` read back


def test_a_run_keeps_the_rows_it_does_not_measure(tmp_path: Path) -> None:
    import json

    from benchmarks.carry_crossing import _with_kept_rows

    def row(variant: str, policy: str, rule: bool, rate: float) -> dict[str, object]:
        return {"variant": variant, "policy": policy, "rise_over_parts": rule, "full_success": rate}

    path = tmp_path / "carry_crossing.json"
    old = [row("chair_mirrored", "skills", False, 0.1), row("chair_mirrored", "oracle", True, 1.0)]
    path.write_text(json.dumps({"date": "2026-12-25T05:00:00+00:00", "seed": 0, "rows": old}))
    new = [row("chair_mirrored", "skills", False, 0.2)]
    merged = _with_kept_rows(new, path)
    assert [(r["policy"], r["full_success"]) for r in merged] == [("oracle", 1.0), ("skills", 0.2)]
    assert merged[0]["measured"] == "2026-12-25 05:00" and merged[0]["seed"] == 0
    assert _with_kept_rows(new, tmp_path / "none.json") == new
