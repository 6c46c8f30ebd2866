"""Contacts of one control step, decoded only when a predicate asks for them.

Most skills never look at contacts, and decoding MuJoCo's contact list into body pairs costs
more per step than the skill's reward. The scene copies the raw geom pairs (one array copy)
and these views turn them into body-name pairs and finger touches on first use.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Set
from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class GeomTables:
    """Per-geom lookups of a compiled model.

    Attributes:
        body: Body id of every geom.
        body_name: Body name of every geom.
        finger_side: 1 for a left-finger geom, 2 for a right-finger geom, 0 otherwise.
        object_body: Body id of every object, by object name.
    """

    body: list[int]
    body_name: list[str]
    finger_side: list[int]
    object_body: dict[str, int]


class ContactTable:
    """The contacts of one instant: raw geom pairs, decoded lazily and once.

    Args:
        geom_pairs: ``(ncon, 2)`` geom ids, copied from ``MjData.contact.geom``.
        tables: Lookups of the model the pairs come from.
    """

    def __init__(self, geom_pairs: np.ndarray, tables: GeomTables) -> None:
        self._pairs = geom_pairs
        self._tables = tables

    @cached_property
    def decoded(self) -> tuple[frozenset[frozenset[str]], dict[str, tuple[bool, bool]]]:
        """Body-name pairs in contact, and per object whether the left/right finger touches it."""
        t = self._tables
        body, names, side = t.body, t.body_name, t.finger_side
        pairs = set()
        touched: tuple[set[int], set[int], set[int]] = (set(), set(), set())  # none, left, right
        for a, b in self._pairs.tolist():
            if names[a] != names[b]:
                pairs.add(frozenset((names[a], names[b])))
            touched[side[a]].add(body[b])
            touched[side[b]].add(body[a])
        left, right = touched[1], touched[2]
        fingers = {name: (b in left, b in right) for name, b in t.object_body.items()}
        return frozenset(pairs), fingers


class BodyContacts(Set[frozenset[str]]):
    """A set of unordered body-name pairs in contact, backed by a :class:`ContactTable`."""

    def __init__(self, table: ContactTable) -> None:
        self._table = table

    def __contains__(self, pair: object) -> bool:
        return pair in self._table.decoded[0]

    def __iter__(self) -> Iterator[frozenset[str]]:
        return iter(self._table.decoded[0])

    def __len__(self) -> int:
        return len(self._table.decoded[0])


class FingerContacts(Mapping[str, tuple[bool, bool]]):
    """Per object, whether the left and the right finger touch it, backed by a :class:`ContactTable`."""

    def __init__(self, table: ContactTable) -> None:
        self._table = table

    def __getitem__(self, obj: str) -> tuple[bool, bool]:
        return self._table.decoded[1][obj]

    def __iter__(self) -> Iterator[str]:
        return iter(self._table.decoded[1])

    def __len__(self) -> int:
        return len(self._table.decoded[1])


class ArrayMapping(Mapping[str, float]):
    """Named scalars read from one copied array (joint values), without building a dict.

    Args:
        values: The values (owned by this mapping; pass a copy).
        index: Position of each name in ``values``.
    """

    def __init__(self, values: np.ndarray, index: Mapping[str, int]) -> None:
        self._values = values
        self._index = index

    def __getitem__(self, name: str) -> float:
        return float(self._values[self._index[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)
