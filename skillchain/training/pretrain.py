"""Warm-starting SAC from the oracle demonstrations in its replay buffer.

The actor is behaviour-cloned (negative log-likelihood of the demonstrated actions under its
squashed Gaussian) while the twin critics take ordinary SAC TD steps on the same batches, so
that when online SAC starts, the critic already values the cloned behaviour instead of pulling
the actor away from it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skillchain.training.demo_sac import critic_td_step


def pretrain_from_demos(model: Any, steps: int, batch_size: int, bc_buffer: Any = None) -> dict[str, float]:
    """Runs ``steps`` joint BC (actor) + TD (critic) updates on the replay buffer.

    Args:
        model: An SB3 SAC model whose replay buffer holds the demonstrations.
        steps: Gradient steps.
        batch_size: Transitions per step.
        bc_buffer: Where the actor's targets come from, when they are not the replay buffer's
            own actions (DAgger: the oracle's labels of states the policy visited, while the
            replay buffer holds the actions that were executed). By default the actor clones
            the very batch the critic learns from.

    Returns:
        Final ``{"bc_nll", "critic_loss"}``.
    """
    import torch as th
    from stable_baselines3.common.utils import polyak_update

    if steps <= 0 or model.replay_buffer.size() == 0:
        return {"bc_nll": float("nan"), "critic_loss": float("nan")}
    model.policy.set_training_mode(True)
    actor, critic, target = model.actor, model.critic, model.critic_target
    bc_nll = critic_loss = np.nan
    for _ in range(steps):
        data = model.replay_buffer.sample(batch_size, env=model._vec_normalize_env)
        ent_coef = th.exp(model.log_ent_coef.detach()) if model.ent_coef_optimizer else model.ent_coef_tensor
        critic_loss = critic_td_step(model, data, ent_coef)

        bc = data if bc_buffer is None else bc_buffer.sample(batch_size)
        mean, log_std, kwargs = actor.get_action_dist_params(bc.observations)
        dist = actor.action_dist.proba_distribution(mean, log_std, **kwargs)
        nll = -dist.log_prob(bc.actions.clamp(-0.999, 0.999)).mean()
        actor.optimizer.zero_grad()
        nll.backward()
        actor.optimizer.step()
        polyak_update(critic.parameters(), target.parameters(), model.tau)
        bc_nll = float(nll.detach())
    return {"bc_nll": bc_nll, "critic_loss": critic_loss}
