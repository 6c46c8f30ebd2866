"""DAgger rounds after behaviour cloning: the oracle labels the states the cloned policy visits.

A clone trained only on the oracle's own trajectories drifts into states the oracle never
shows it (Ross et al., 2011): in place, a cup held at the edge of the arm's reach stops short
of the counter, the oracle lets go there after one step, and its demos hold almost no such
state. Each round runs the current policy, asks the oracle what it would have done in every
state it reached, and clones those labels together with the demonstrations.

The executed transitions go into the replay buffer (the critics learn from what really
happened); the labels go into DemoSAC's demonstration buffer, which both the pretraining
between rounds and DemoSAC's online BC term read.
"""

from __future__ import annotations

import sys

import numpy as np

from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import policy_actor
from skillchain.skills.base import Skill
from skillchain.skills.env import SkillEnv
from skillchain.skills.rollout import Transition, rollout
from skillchain.training.demo_sac import DemoSAC
from skillchain.training.demos import BufferWriter
from skillchain.training.pretrain import pretrain_from_demos


def dagger_round(model: DemoSAC, env: SkillEnv, episodes: int, rng: np.random.Generator) -> dict[str, float]:
    """Runs the model's deterministic policy for ``episodes`` episodes, labelling every state.

    Args:
        model: Its replay buffer receives the executed transitions, its demonstration buffer
            the same transitions with the oracle's action in place of the policy's.
        env: A skill env with flat observations (not the training env).
        episodes: Episodes to run.
        rng: Source of the episode seeds.

    Returns:
        ``{"episodes", "transitions", "success_rate", "disagreement"}``: the policy's success in
        these episodes, and the mean distance between its actions and the oracle's.
    """
    assert model.demo_buffer is not None
    labels = model.demo_buffer
    policy = policy_actor(model, env.goal_obs)
    gap = 0.0
    label = np.zeros(0, dtype=np.float32)

    def act(skill: Skill, state: WorldState) -> np.ndarray:
        nonlocal label
        label = skill.oracle(state).astype(np.float32)  # in the state the policy acts in
        return policy(skill, state)

    executed, labelled = BufferWriter(model.replay_buffer), BufferWriter(labels)

    def record(step: Transition) -> None:
        nonlocal gap
        executed.add(step)
        labelled.add(step, label)
        gap += float(np.linalg.norm(step.action - label))

    runs = [rollout(env, act, int(rng.integers(2**31)), on_step=record) for _ in range(episodes)]
    executed.flush()
    labelled.flush()
    transitions = sum(r.steps for r in runs)
    return {
        "episodes": float(episodes),
        "transitions": float(transitions),
        "success_rate": sum(r.success for r in runs) / episodes if episodes else 0.0,
        "disagreement": gap / transitions if transitions else 0.0,
    }


def run_dagger(
    model: DemoSAC,
    env: SkillEnv,
    *,
    rounds: int,
    episodes: int,
    bc_steps: int,
    batch_size: int,
    rng: np.random.Generator,
) -> list[dict[str, float]]:
    """``rounds`` DAgger rounds, each followed by ``bc_steps`` of BC (on the demonstration
    buffer) + TD.

    Returns:
        Per round, :func:`dagger_round`'s statistics and the pretraining's final losses.
    """
    out = []
    for k in range(rounds):
        stats = dagger_round(model, env, episodes, rng)
        # A round takes minutes; say how the clone did in it.
        print(
            f"dagger round {k + 1}/{rounds}: the clone succeeded in {stats['success_rate']:.0%}",
            file=sys.stderr,
        )
        out.append(stats | pretrain_from_demos(model, bc_steps, batch_size, model.demo_buffer))
    return out
