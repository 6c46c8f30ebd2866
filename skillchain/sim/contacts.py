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
    def body_pairs(self) -> np.ndarray:
        """``(ncon, 2)`` body ids of the pairs in contact."""
        return np.asarray(self._tables.body, dtype=np.int64)[self._pairs]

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


class GroundedParticles(Mapping[str, np.ndarray]):
    """Per particle group, which particles rest on something that holds no particles: touch
    the table, the floor, a counter or a cabinet (not a container, the robot or another
    particle), or touch a particle that does (a heap or a column of water on the counter).
    Backed by a :class:`ContactTable`, decoded on first use.

    Args:
        table: The contacts of the instant.
        groups: Body ids of every group's particles, in release order.
        holds: Per body id, whether it may hold particles (they touch it and are not lost).
        released: Per group flowing from a faucet, how many have left its reservoir (the
            others are parked and touch nothing).
    """

    def __init__(
        self,
        table: ContactTable,
        groups: Mapping[str, np.ndarray],
        holds: np.ndarray,
        released: Mapping[str, int],
    ) -> None:
        self._table, self._groups, self._holds, self._released = table, groups, holds, released

    @cached_property
    def _grounded(self) -> np.ndarray:
        """Per body id, whether it touches a body that holds no particles, or (a particle) one
        that is grounded."""
        pairs = self._table.body_pairs
        a, b = pairs[:, 0], pairs[:, 1]
        grounded = np.zeros(len(self._holds), dtype=bool)
        grounded[a[~self._holds[b]]] = True
        grounded[b[~self._holds[a]]] = True
        particle = np.zeros(len(self._holds), dtype=bool)
        for ids in self._groups.values():
            particle[ids] = True
        both = particle[a] & particle[b]
        a, b = a[both], b[both]
        while True:  # along particle-particle contacts, until nothing changes
            before = int(grounded.sum())
            grounded[a[grounded[b]]] = True
            grounded[b[grounded[a]]] = True
            if int(grounded.sum()) == before:
                return grounded

    def __getitem__(self, group: str) -> np.ndarray:
        grounded = self._grounded[self._groups[group]]
        grounded[self._released.get(group, len(grounded)) :] = False
        return grounded

    def __iter__(self) -> Iterator[str]:
        return iter(self._groups)

    def __len__(self) -> int:
        return len(self._groups)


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
