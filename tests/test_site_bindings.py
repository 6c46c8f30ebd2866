"""Skills that take a point (carry's `to`, place's `on`) may bind a site such as a leg socket."""

from __future__ import annotations

import numpy as np
import pytest

from skillchain.errors import UnknownNameError
from skillchain.sim.spec import SceneSpec
from skillchain.skills.carry import Carry, CarryParams, target_top
from skillchain.skills.place import Place

from .conftest import make_state

SCENE = SceneSpec.model_validate(
    {
        "objects": [
            {"name": "top", "type": "table_top", "size": [0.15, 0.12, 0.012]},
            {"name": "leg", "type": "cylinder", "size": [0.015, 0.07]},
        ]
    }
)


def test_site_bindings_are_checked_against_the_objects_sites() -> None:
    Carry.check_bindings({"object": "leg", "to": "top/socket2"}, SCENE)
    Place.check_bindings({"object": "leg", "on": "top/socket0"}, SCENE)
    with pytest.raises(ValueError, match=r"not a site of 'top'.*socket0"):
        Carry.check_bindings({"object": "leg", "to": "top/socket9"}, SCENE)
    with pytest.raises(UnknownNameError, match="did you mean"):
        Carry.check_bindings({"object": "leg", "to": "tpo/socket0"}, SCENE)
    with pytest.raises(ValueError, match="'top/socket0' is a table_top/socket site"):
        Carry.check_bindings({"object": "top/socket0", "to": "top"}, SCENE)  # object roles take objects


def test_carry_aims_over_a_site() -> None:
    s = make_state(
        objects={"leg": (0.0, 0.0, 0.95), "top": (0.1, 0.1, 0.81)},
        sites={"top/socket0": (0.05, 0.06, 0.822)},
        extents={"leg": (0.015, 0.015, 0.07), "top": (0.15, 0.12, 0.012)},
    )
    assert np.allclose(target_top(s, "top/socket0"), [0.05, 0.06, 0.822])
    c = Carry({"object": "leg", "to": "top/socket0"}, CarryParams(), 60, clearance=0.03)
    assert np.allclose(c.carry_point(s), [0.05, 0.06, 0.822 + 0.03 + 0.07])
