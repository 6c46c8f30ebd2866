from __future__ import annotations

import pytest

from skillchain.metrics import wilson_interval


def test_wilson_matches_reference_values() -> None:
    # Reference: Wilson 95% for 190/200 is (0.9102, 0.9727); for 0/20 the upper bound is 0.1611.
    lo, hi = wilson_interval(190, 200)
    assert lo == pytest.approx(0.9102, abs=1e-3) and hi == pytest.approx(0.9727, abs=1e-3)
    assert wilson_interval(0, 20) == (0.0, pytest.approx(0.1611, abs=1e-3))
    assert wilson_interval(20, 20)[1] == 1.0


def test_wilson_edge_cases() -> None:
    assert wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson_interval(5, 3)
