"""Oracle demonstrations of a whole task in the flat env, for the flat SAC baseline.

The hierarchy's skills each learnt from oracle demonstrations of their own; the flat learner
gets as many transitions, of whole tasks: the task's subtasks played in order by the skills'
oracles, every control step going through the flat :class:`~skillchain.tasks.env.TaskEnv` so
that its observation, reward and ends are the flat env's. An oracle's 4-vector is recorded as
the full controller action the scene applied (the hand's rotation filled in).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.curricula.recorded import recorded_sequences
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.spec import SceneSpec
from skillchain.sim.world_state import WorldState
from skillchain.skills.rollout import Transition
from skillchain.tasks.env import TaskEnv
from skillchain.training.demos import BufferWriter


class _EpisodeOverError(Exception):
    """The flat env's episode ended (complete or at its horizon) while the oracles played."""


class _ThroughEnv:
    """A :class:`~skillchain.sim.scene.SceneLike` whose steps go through a flat task env and
    are recorded as its transitions (what :func:`~skillchain.skills.runner.run_chain` needs of
    a scene: ``state`` and ``step``)."""

    def __init__(
        self,
        env: TaskEnv,
        obs: np.ndarray,
        record: Callable[[Transition], None],
        noise: float,
        rng: np.random.Generator,
    ) -> None:
        self.env, self.obs, self.record, self.noise, self.rng = env, obs, record, noise, rng
        self.spec: SceneSpec = env.scene.spec
        self.info: dict[str, Any] = {}
        """The flat env's ``info`` of the last step."""

    @property
    def state(self) -> WorldState:
        return self.env.scene.state

    def step(self, controller_action: np.ndarray) -> WorldState:
        action = self.env.scene.full_action(np.asarray(controller_action, dtype=np.float64))
        if self.noise > 0:
            action = action + self.noise * self.rng.standard_normal(action.shape)
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.record(Transition(self.obs, obs, action, float(reward), terminated, truncated, info))
        self.obs, self.info = obs, info
        if terminated or truncated:
            raise _EpisodeOverError
        return self.env.scene.state

    def reset(self, rng: np.random.Generator, *, reseeded: bool = False) -> WorldState:
        raise NotImplementedError("the oracles play from the flat env's own reset")

    def snapshot(self) -> Snapshot:
        return self.env.scene.snapshot()

    def restore(self, snap: Snapshot) -> WorldState:
        raise NotImplementedError("the oracles play forward only")

    def render(self, width: int = 320, height: int = 240, camera: str = "frontview") -> np.ndarray:
        return self.env.scene.render(width, height, camera)

    def move_object(self, name: str, x: float, y: float, yaw: float) -> WorldState:
        raise NotImplementedError("the oracles disturb nothing")

    def close(self) -> None:
        """The flat env owns its scene."""


def demo_orders(env: TaskEnv, order_from: Path | None) -> list[list[str]]:
    """The orders demonstrations play the subtasks in: the successful episodes' of the
    evaluation JSON ``order_from``, or the task file's.

    Raises:
        CurriculumError: ``order_from`` is unreadable, of another task, or holds no success.
    """
    if order_from is None:
        return [list(env.graph.ids)]
    return recorded_sequences(order_from, env.graph.ids)


def add_task_demonstrations(
    env: TaskEnv,
    buffers: Sequence[Any],
    transitions: int,
    orders: Sequence[Sequence[str]],
    noise: float,
    rng: np.random.Generator,
) -> dict[str, float]:
    """Plays whole tasks with the oracles in ``env`` until ``transitions`` steps are recorded,
    and adds every one to ``buffers``.

    Args:
        env: A flat task env (not the training env, so its episode stream is untouched).
        buffers: SB3 replay buffers.
        transitions: Transitions to record (the last episode is cut there).
        orders: Subtask orders; each episode plays one, drawn uniformly.
        noise: Std of Gaussian noise on each controller command.
        rng: Source of the episode seeds, the orders, the oracles' parameters and the noise.

    Returns:
        ``{"episodes", "transitions", "success_rate"}`` of the demonstrations.
    """
    writers = [BufferWriter(b) for b in buffers]
    recorded, episodes, successes = 0, 0, 0
    actors = env.prefix.actors_of("oracle")

    class _FullError(Exception):
        """As many transitions as asked for are recorded."""

    def record(step: Transition) -> None:
        nonlocal recorded
        if recorded >= transitions:
            raise _FullError
        for w in writers:
            w.add(step)
        recorded += 1

    while recorded < transitions:
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        order = orders[int(rng.integers(len(orders)))]
        through = _ThroughEnv(env, obs, record, noise, rng)
        episodes += 1
        try:
            env.prefix.run(through, order, actors, rng)
        except _EpisodeOverError:
            pass
        except _FullError:
            break
        successes += int(bool(through.info.get("is_success")))
    for w in writers:
        w.flush()
    return {
        "episodes": float(episodes),
        "transitions": float(recorded),
        "success_rate": successes / episodes if episodes else 0.0,
    }
