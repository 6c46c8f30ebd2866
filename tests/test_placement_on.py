"""``placement: {on: [...]}``: an object standing on one of several boxes, drawn per reset, in
the kinematic stand-in and in the real scene, and the spec's refusals."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from skillchain.graph.spec import load_task_spec
from skillchain.sim.kinematic import KinematicScene
from skillchain.sim.spec import SceneSpec
from skillchain.sim.world_state import WorldState

from .conftest import ROOT

FREE_PAD = ROOT / "tasks" / "free_pad_goal.yaml"


def _host(state: WorldState) -> str:
    """The pad the crate stands on (its centre over the pad's, its bottom on the pad's top)."""
    crate = state.objects["crate"].pos
    for pad in ("pad_a", "pad_b"):
        p = state.objects[pad].pos
        top = p[2] + state.extents[pad][2]
        bottom = crate[2] - state.extents["crate"][2]
        if np.linalg.norm(crate[:2] - p[:2]) < 0.02 and abs(bottom - top) < 0.003:
            return pad
    raise AssertionError(f"the crate stands on no pad: {crate}")


def test_the_crate_stands_on_either_pad_drawn_per_reset() -> None:
    spec = load_task_spec(FREE_PAD)
    scene = KinematicScene(spec.scene)
    hosts = [_host(scene.reset(np.random.default_rng(s), reseeded=True)) for s in range(20)]
    assert {"pad_a", "pad_b"} == set(hosts) and 4 <= hosts.count("pad_a") <= 16
    again = [_host(scene.reset(np.random.default_rng(s), reseeded=True)) for s in range(20)]
    assert again == hosts


@pytest.mark.mujoco
def test_the_real_scene_draws_the_same_pads_as_the_stand_in() -> None:
    from skillchain.sim.scene import Scene

    spec = load_task_spec(FREE_PAD)
    real, kin = Scene(spec.scene), KinematicScene(spec.scene)
    for s in range(4):
        a = real.reset(np.random.default_rng(s), reseeded=True)
        b = kin.reset(np.random.default_rng(s), reseeded=True)
        assert _host(a) == _host(b)
        for _ in range(10):  # it rests there
            a = real.step(np.zeros(4))
        assert _host(a) == _host(b)
    real.close()


def _scene(**crate: object) -> dict[str, object]:
    return {
        "objects": [
            {"name": "pad_a", "type": "box", "size": [0.05, 0.05, 0.005]},
            {"name": "bowl", "type": "bowl", "size": [0.08, 0.03]},
            {"name": "crate", "type": "box", "size": [0.03, 0.03, 0.02], "placement": crate},
        ]
    }


@pytest.mark.parametrize(
    ("placement", "message"),
    [
        ({"on": ["pad_a", "bowl"]}, "must name box objects"),
        ({"on": ["nowhere"]}, "must name box objects"),
        ({"on": ["pad_a", "pad_a"]}, "names a box twice"),
        ({"on": "pad_a", "inside": "bowl"}, "not both"),
    ],
)
def test_bad_on_placements_are_refused(placement: dict[str, object], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        SceneSpec.model_validate(_scene(**placement))
    assert SceneSpec.model_validate(_scene(on="pad_a")).object("crate").placement.on == ("pad_a",)
