"""SAC whose actor keeps learning from the oracle's demonstrations (Q-filtered BC).

Plain SAC warm-started by behaviour cloning tends to lose the cloned behaviour in its first
online updates: the critic, trained on demonstrations only, over-values actions the demos never
took and the actor follows it. Following Nair et al. 2018 ("Overcoming exploration in RL with
demonstrations"), every actor update here adds a behaviour-cloning term on a batch of
demonstrations, applied only where the critic rates the demonstrated action above the policy's
own (the Q-filter), so the demos steer the actor until it has learnt something better.

Two further guards against that collapse, both off by default: a critic warm-up (the first
``critic_warmup`` online updates train only the critics, on the cloned policy's own data,
before the actor follows them) and, as in TD3+BC (Fujimoto & Gu 2021), dividing the actor's
Q term by the batch's mean |Q| so that the BC weight means the same whatever the reward scale.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
import torch.nn.functional as F
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.utils import polyak_update


def critic_td_step(model: SAC, batch: Any, ent_coef: th.Tensor) -> float:
    """One gradient step of SAC's twin critics towards the soft TD target; returns the loss."""
    with th.no_grad():
        next_a, next_logp = model.actor.action_log_prob(batch.next_observations)
        next_q = th.cat(model.critic_target(batch.next_observations, next_a), dim=1)
        next_q = th.min(next_q, dim=1, keepdim=True)[0] - ent_coef * next_logp.reshape(-1, 1)
        target = batch.rewards + (1 - batch.dones) * model.gamma * next_q
    loss = 0.5 * sum(F.mse_loss(q, target) for q in model.critic(batch.observations, batch.actions))
    model.critic.optimizer.zero_grad()
    loss.backward()  # type: ignore[union-attr]
    model.critic.optimizer.step()
    return float(loss.item())  # type: ignore[union-attr]


class DemoSAC(SAC):
    """SAC + a Q-filtered behaviour-cloning loss on a separate demonstration buffer.

    Args:
        *args: As for :class:`stable_baselines3.SAC`.
        bc_weight: Weight of the BC term in the actor loss (0: plain SAC).
        critic_warmup: Online updates, counted from the first, that leave the actor and the
            temperature alone.
        q_normalize: Divide the actor's SAC term by the mean |Q| of its batch.
        **kwargs: As for :class:`stable_baselines3.SAC`.
    """

    def __init__(
        self,
        *args: Any,
        bc_weight: float = 1.0,
        critic_warmup: int = 0,
        q_normalize: bool = False,
        **kwargs: Any,
    ) -> None:
        self.bc_weight = bc_weight
        self.critic_warmup = critic_warmup
        self.q_normalize = q_normalize
        self.demo_buffer: ReplayBuffer | None = None
        super().__init__(*args, **kwargs)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "demo_buffer"]  # saved next to the replay buffer

    def make_demo_buffer(self, size: int) -> ReplayBuffer:
        """Creates (and keeps) an empty demonstration buffer matching the env's spaces."""
        self.demo_buffer = ReplayBuffer(
            size,
            self.observation_space,
            self.action_space,
            device=self.device,
            n_envs=1,
            handle_timeout_termination=True,
        )
        return self.demo_buffer

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        """SAC updates; the actor loss also pulls towards Q-filtered demonstrated actions."""
        self.policy.set_training_mode(True)
        optimizers = [self.actor.optimizer, self.critic.optimizer]
        if self.ent_coef_optimizer is not None:
            optimizers.append(self.ent_coef_optimizer)
        self._update_learning_rate(optimizers)
        logs: dict[str, list[float]] = {"actor": [], "critic": [], "ent_coef": [], "bc": [], "q_filter": []}
        use_demos = self.bc_weight > 0 and self.demo_buffer is not None and self.demo_buffer.size() > 0

        for step in range(gradient_steps):
            warming = self._n_updates + step < self.critic_warmup
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            actions_pi, log_prob = self.actor.action_log_prob(batch.observations)
            log_prob = log_prob.reshape(-1, 1)

            # Temperature: automatic (towards the target entropy) or fixed.
            if self.ent_coef_optimizer is not None and self.log_ent_coef is not None and not warming:
                ent_coef = th.exp(self.log_ent_coef.detach())
                assert isinstance(self.target_entropy, float)
                ent_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
                self.ent_coef_optimizer.zero_grad()
                ent_loss.backward()
                self.ent_coef_optimizer.step()
            elif self.log_ent_coef is not None:
                ent_coef = th.exp(self.log_ent_coef.detach())
            else:
                ent_coef = self.ent_coef_tensor
            logs["ent_coef"].append(float(ent_coef.item()))

            logs["critic"].append(critic_td_step(self, batch, ent_coef))
            if warming:
                if step % self.target_update_interval == 0:
                    polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                continue

            # Actor: the SAC objective, plus BC on demos where the demo action looks better.
            q_pi = th.min(th.cat(self.critic(batch.observations, actions_pi), dim=1), dim=1, keepdim=True)[0]
            actor_loss = (ent_coef * log_prob - q_pi).mean()
            if self.q_normalize:
                actor_loss = actor_loss / q_pi.abs().mean().detach().clamp(min=1e-3)
            if use_demos:
                assert self.demo_buffer is not None
                demo = self.demo_buffer.sample(batch_size)
                mean_a = self.actor(demo.observations, deterministic=True)
                with th.no_grad():
                    q_demo = th.min(th.cat(self.critic(demo.observations, demo.actions), dim=1), dim=1)[0]
                    q_mean = th.min(th.cat(self.critic(demo.observations, mean_a), dim=1), dim=1)[0]
                    keep = (q_demo > q_mean).float()
                per_sample = ((mean_a - demo.actions) ** 2).sum(dim=1)
                bc = (keep * per_sample).sum() / keep.sum().clamp(min=1.0)
                actor_loss = actor_loss + self.bc_weight * bc
                logs["bc"].append(float(bc.item()))
                logs["q_filter"].append(float(keep.mean().item()))
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()
            logs["actor"].append(float(actor_loss.item()))

            if step % self.target_update_interval == 0:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
                polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)

        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in logs.items():
            if values:
                self.logger.record(
                    f"train/{key}" + ("_loss" if key in ("actor", "critic", "bc") else ""),
                    float(np.mean(values)),
                )
