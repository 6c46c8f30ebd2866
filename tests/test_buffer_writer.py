"""Single transitions into vectorised replay buffers: rows of K, each transition once."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from skillchain.skills.rollout import Transition
from skillchain.training.demos import BufferWriter


def _step(k: int, truncated: bool = False) -> Transition:
    return Transition(
        obs=np.full(3, k, dtype=np.float32),
        action=np.full(2, k / 10, dtype=np.float32),
        reward=float(k),
        next_obs=np.full(3, k + 1, dtype=np.float32),
        terminated=False,
        truncated=truncated,
        info={},
    )


def _buffer(n_envs: int) -> ReplayBuffer:
    box = spaces.Box(-100, 100, (3,), np.float32)
    act = spaces.Box(-1, 1, (2,), np.float32)
    return ReplayBuffer(64, box, act, device="cpu", n_envs=n_envs, handle_timeout_termination=True)


def test_one_env_gets_one_transition_per_add() -> None:
    buf = _buffer(1)
    writer = BufferWriter(buf)
    for k in range(5):
        writer.add(_step(k))
    writer.flush()
    assert buf.size() == 5 and buf.rewards[:5, 0].tolist() == [0, 1, 2, 3, 4]


def test_two_envs_get_rows_of_two_and_a_padded_last_row() -> None:
    buf = _buffer(2)
    writer = BufferWriter(buf)
    for k in range(5):
        writer.add(_step(k, truncated=k == 1), np.zeros(2, np.float32) if k == 4 else None)
    assert buf.size() == 2  # rows (0, 1) and (2, 3); 4 waits for its row
    writer.flush()
    assert buf.size() == 3
    assert buf.rewards[:3].tolist() == [[0, 1], [2, 3], [4, 4]]  # each once, the last row padded
    assert buf.observations[1, 1].tolist() == [3, 3, 3] and buf.next_observations[1, 1].tolist() == [4, 4, 4]
    assert buf.actions[2].tolist() == [[0, 0], [0, 0]]  # a label replaces the executed action
    assert buf.timeouts[0].tolist() == [0, 1]  # a time-limit end in its own column bootstraps
