from __future__ import annotations

import pytest

from skillchain.errors import UnknownNameError
from skillchain.registry import Registry


def test_register_returns_item_and_lists_names() -> None:
    reg: Registry[type] = Registry("widget")

    @reg.register("alpha")
    class Alpha:
        pass

    assert reg.get("alpha") is Alpha
    assert "alpha" in reg and len(reg) == 1 and reg.names() == ["alpha"]


def test_duplicate_name_raises() -> None:
    reg: Registry[int] = Registry("widget")
    reg.add("a", 1)
    with pytest.raises(ValueError, match="already registered"):
        reg.add("a", 2)


def test_unknown_name_suggests_close_match() -> None:
    reg: Registry[int] = Registry("skill")
    for name in ("reach", "grasp", "lift"):
        reg.add(name, 0)
    with pytest.raises(UnknownNameError) as exc:
        reg.get("reahc")
    assert "did you mean 'reach'" in str(exc.value)
    with pytest.raises(UnknownNameError) as exc:
        reg.get("zzz")
    assert "did you mean" not in str(exc.value) and "known: grasp, lift, reach" in str(exc.value)
