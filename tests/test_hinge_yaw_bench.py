"""``benchmarks.hinge_yaw``'s turned specs (no physics): one kind, its ranges, the yaw replaced."""

from __future__ import annotations

import pytest

from benchmarks.hinge_yaw import SPEC, turned_spec
from skillchain.specio import read_yaml


@pytest.fixture(scope="module")
def base() -> dict:
    return read_yaml(SPEC)[0]


def test_faucet_keeps_its_own_placement_with_the_yaw_replaced(base: dict) -> None:
    spec = turned_spec(base, "faucet", (0.6, 1.0))
    (obj,) = spec.scene.objects
    faucet = next(v for v in base["scene"]["objects"][0]["variants"] if v["type"] == "faucet")
    assert obj.type == "faucet"
    assert [v.type for v in obj.variants] == ["faucet"]
    assert tuple(obj.placement.yaw) == (0.6, 1.0)
    assert tuple(obj.placement.x) == tuple(faucet["placement"]["x"])
    assert tuple(obj.placement.y) == tuple(faucet["placement"]["y"])


def test_door_takes_the_objects_placement_and_leaves_the_base_untouched(base: dict) -> None:
    before = repr(base)
    spec = turned_spec(base, "hinged_cabinet", (-1.6, -1.0))
    (obj,) = spec.scene.objects
    assert obj.type == "hinged_cabinet" and len(obj.variants) == 1
    assert tuple(obj.placement.yaw) == (-1.6, -1.0)
    assert tuple(obj.placement.x) == tuple(base["scene"]["objects"][0]["placement"]["x"])
    assert repr(base) == before


def test_a_kind_the_spec_does_not_draw_is_an_error(base: dict) -> None:
    with pytest.raises(KeyError, match="drawer"):
        turned_spec(base, "drawer", (0.0, 0.1))
