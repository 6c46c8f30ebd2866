"""Small-vector geometry on plain floats.

Rewards and predicates run every control step on 2- and 3-vectors, where numpy's per-call
cost dominates; these helpers do the same arithmetic in C-level ``math`` calls.
"""

from __future__ import annotations

import math
from collections.abc import Iterable


def norm(v: Iterable[float]) -> float:
    """Euclidean length of a short vector."""
    return math.hypot(*v)


def distance(a: Iterable[float], b: Iterable[float]) -> float:
    """Euclidean distance between two points."""
    return math.dist(tuple(a), tuple(b))
