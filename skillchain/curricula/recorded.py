"""The order a backward curriculum plays a goal-only task in, read from recorded successes.

A goal-only task lists its subtasks in no meaningful order (shuffled on purpose), so its
stages cannot come from the file. They come from episodes that succeeded: an evaluation's JSON
(``skillchain evaluate … --json``, of an oracle-actor high level or of a learner) holds every
episode's attempts in order. Each successful episode gives a sequence: its successful attempts,
in the order they ended. The order is the longest sequence that at least ``agreement`` of those
episodes begin with, built subtask by subtask (at each position, the subtask that most of the
agreeing episodes did next). Where the successes part ways (a choice between two pads, two leg
orders), the order stops: the curriculum starts no later than the last point they share, and
what comes after is the learner's to choose.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from skillchain.errors import CurriculumError


def success_sequences(per_episode: Sequence[dict[str, Any]]) -> list[list[str]]:
    """The successful attempts of every successful episode, in order, each subtask once
    (an evaluation's ``per_episode`` records; success is ``goal_met`` if the task has a goal,
    else every ``done`` flag)."""
    out = []
    for e in per_episode:
        ok = e["goal_met"] if "goal_met" in e else all(e["done"].values())
        if not ok:
            continue
        done = [a["subtask"] for a in e["attempts"] if a["success"]]
        # A subtask done again (after a disturbance or a failure undid it) counts where it was
        # last done: that is the run the rest of the episode built on.
        last = {sid: i for i, sid in enumerate(done)}
        out.append([sid for i, sid in enumerate(done) if last[sid] == i])
    return out


def shared_order(sequences: Sequence[Sequence[str]], agreement: float) -> list[str]:
    """The longest order that at least ``agreement`` of ``sequences`` begin with (each step the
    most common next subtask among the sequences that agree so far).

    Raises:
        CurriculumError: No sequences, or ``agreement`` not in (0, 1].
    """
    if not sequences:
        raise CurriculumError("no successful episode recorded: nothing to order the stages by")
    if not 0.0 < agreement <= 1.0:
        raise CurriculumError(f"agreement {agreement} is not in (0, 1]")
    need = agreement * len(sequences)
    order: list[str] = []
    agreeing = [list(s) for s in sequences]
    while True:
        nexts = Counter(s[len(order)] for s in agreeing if len(s) > len(order))
        if not nexts:
            return order
        sid, count = nexts.most_common(1)[0]
        if count < need:
            return order
        agreeing = [s for s in agreeing if len(s) > len(order) and s[len(order)] == sid]
        order.append(sid)


def recorded_sequences(path: Path, subtasks: Sequence[str]) -> list[list[str]]:
    """:func:`success_sequences` of the evaluation JSON at ``path``.

    Raises:
        CurriculumError: The file is unreadable, records another task's subtasks, or no
            success.
    """
    try:
        data = json.loads(path.read_text())
        per_episode = data["per_episode"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CurriculumError(f"{path}: not an evaluation JSON with per_episode records ({exc})") from None
    recorded = set(per_episode[0]["done"]) if per_episode else set()
    if recorded != set(subtasks):
        raise CurriculumError(
            f"{path} records the subtasks {sorted(recorded)}, not the task's {sorted(subtasks)}"
        )
    sequences = success_sequences(per_episode)
    if not sequences:
        raise CurriculumError(f"{path}: no successful episode recorded: nothing to order the subtasks by")
    return sequences


def recorded_order(path: Path, agreement: float, subtasks: Sequence[str]) -> list[str]:
    """:func:`shared_order` of the successes recorded in the evaluation JSON at ``path``.

    Raises:
        CurriculumError: The file is unreadable, records another task's subtasks, or no
            success.
    """
    return shared_order(recorded_sequences(path, subtasks), agreement)
