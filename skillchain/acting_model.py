"""A saved stable-baselines3 model read back to act with: its policy network, no optimizers.

``SAC.load`` / ``MaskablePPO.load`` rebuild the whole algorithm, optimizers included, and
building torch's first optimizer imports ``torch._dynamo`` (about 1 s here, 1.5 s on a busy
core). An evaluation needs none of it: every evaluation, and every Ray worker of a parallel
one, paid that second before its first episode. :func:`load_acting_model` builds the saved
policy class with the saved arguments, fills it with the saved weights (exact match) and acts
through the policy's own ``predict``, the method the algorithm's ``predict`` calls: the
actions are the same numbers.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.errors import CheckpointError


class _NoOptimizer:
    """Stands in for the optimizers a policy builds in its constructor: acting needs none."""

    def __init__(self, params: Iterable[Any], **kwargs: Any) -> None:
        del params, kwargs


@dataclass
class ActingModel:
    """A trained policy, as the parts of an SB3 algorithm that acting uses.

    Attributes:
        policy: The SB3 policy (``policy.state_dict()`` is the saved one, key for key).
    """

    policy: Any

    @property
    def observation_space(self) -> Any:
        return self.policy.observation_space

    @property
    def action_space(self) -> Any:
        return self.policy.action_space

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
        action_masks: np.ndarray | None = None,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The policy's action, as the algorithm's ``predict`` gives it (``action_masks``
        only for a maskable policy)."""
        if action_masks is not None:
            return self.policy.predict(
                observation, state, episode_start, deterministic, action_masks=action_masks
            )
        return self.policy.predict(observation, state, episode_start, deterministic)


def load_acting_model(path: Path) -> ActingModel:
    """Reads the policy of an SB3 model zip (any algorithm) for acting, on the CPU.

    Raises:
        CheckpointError: The file is missing, damaged, or its weights do not fit its policy.
    """
    from stable_baselines3.common.save_util import load_from_zip_file

    try:
        data, params, _ = load_from_zip_file(path, device="cpu")
    except Exception as exc:  # zip/pickle errors come in many types
        raise CheckpointError(f"{path}: cannot be loaded ({exc})") from exc
    if data is None or "policy" not in params or "policy_class" not in data:
        raise CheckpointError(f"{path}: not a stable-baselines3 model (no policy in it)")
    kwargs = dict(data.get("policy_kwargs") or {})
    kwargs.pop("device", None)
    arch = kwargs.get("net_arch")
    if arch and isinstance(arch, list) and isinstance(arch[0], dict):  # SB3 < 1.8 layout, as SB3 reads it
        kwargs["net_arch"] = arch[0]
    if data.get("use_sde") and "use_sde" not in kwargs:  # on-policy algorithms pass it on their own
        kwargs["use_sde"] = True
    kwargs["optimizer_class"] = _NoOptimizer
    try:
        policy = data["policy_class"](
            data["observation_space"], data["action_space"], lambda _progress: 0.0, **kwargs
        )
        policy.load_state_dict(params["policy"])  # strict: every saved weight, and only those
    except (RuntimeError, TypeError, KeyError) as exc:
        first = str(exc).splitlines()[0]
        raise CheckpointError(f"{path}: its weights do not fit its policy ({first})") from exc
    policy.set_training_mode(False)
    if data.get("use_sde"):
        policy.reset_noise()  # as SB3's load does
    return ActingModel(policy)
