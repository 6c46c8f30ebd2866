"""The skill library: ``skills/library/<name>/{policy.zip, card.json}``.

A card says what a policy was trained on (the env hash of its spec, its spaces), how (steps,
wall time, seed, command) and how well it does on held-out episodes. Loading checks the card
against the current spec, so a policy never silently runs in an env it was not trained for.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import gymnasium as gym
from pydantic import ValidationError

from skillchain.acting_model import ActingModel, load_acting_model
from skillchain.checkpoints import copy_atomic, write_atomic
from skillchain.errors import CheckpointError
from skillchain.metrics import SkillEvalResult
from skillchain.paths import LIBRARY
from skillchain.skills.actors import Actor, oracle_actor, policy_actor
from skillchain.skills.base import SKILLS, skill_spaces
from skillchain.skills.spec import SkillSpec, resolve_skill_spec
from skillchain.specio import FrozenModel

POLICY_FILE, CARD_FILE = "policy.zip", "card.json"
PREVIOUS_CARD_FILE = "card.prev.json"
"""The card a new one replaced (by a re-evaluation or a new ship), kept beside it."""


class HeldOut(FrozenModel):
    """Held-out evaluation recorded on a card."""

    episodes: int
    successes: int
    success_rate: float
    ci95: tuple[float, float]
    seed: int
    seed_stream: str = "HELD_OUT"

    @classmethod
    def from_result(cls, result: SkillEvalResult, stream: str = "HELD_OUT") -> HeldOut:
        """From a :class:`~skillchain.metrics.SkillEvalResult`."""
        return cls(
            episodes=result.episodes,
            successes=result.successes,
            success_rate=result.success_rate,
            ci95=result.ci95,
            seed=result.seed,
            seed_stream=stream,
        )


class Card(FrozenModel):
    """What a shipped policy is and how it was made."""

    skill: str
    spec_path: str
    spec_hash: str
    observation_space: str
    action_space: str
    algorithm: str
    env_steps: int
    demo_transitions: int
    dagger_transitions: int = 0  # oracle-labelled states of the clone's own episodes
    dagger_success: list[float] | None = None  # the clone's success in each DAgger round
    wall_time_s: float
    seed: int
    held_out: HeldOut
    chain_start: HeldOut | None = None
    sim_timestep: float
    control_freq: float
    controller_impl: str = "robosuite"  # cards from before the fast controller were trained under robosuite's
    n_envs: int = 1  # envs that collected in parallel
    command: str
    run_dir: str | None = None
    selected_step: int | None = None  # with train.select: best, the step of the shipped model
    created: str
    versions: dict[str, str]

    def write(self, folder: Path) -> None:
        """Writes ``card.json`` into ``folder`` (atomically; the card it replaces, if any, is
        kept as ``card.prev.json``)."""
        card = folder / CARD_FILE
        if card.exists():
            copy_atomic(card, folder / PREVIOUS_CARD_FILE)
        write_atomic(card, self.model_dump_json(indent=2) + "\n")


def read_card(folder: Path) -> Card:
    """Reads a card.

    Raises:
        CheckpointError: If it is missing or malformed.
    """
    path = folder / CARD_FILE
    try:
        return Card.model_validate(json.loads(path.read_text()))
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no card") from None
    except (ValueError, ValidationError) as exc:
        raise CheckpointError(f"{path}: malformed card ({str(exc).splitlines()[0]})") from None


@dataclass(frozen=True)
class Spaces:
    """The observation and action spaces a policy must have been trained for."""

    observation_space: gym.Space[Any]
    action_space: gym.Space[Any]


def check_compatible(
    card: Card, spec: SkillSpec, where: Path, env: Spaces | gym.Env[Any, Any], *, off_spec: bool = False
) -> None:
    """Raises CheckpointError unless the card matches ``spec`` and ``env``'s spaces (with
    ``off_spec``, the spaces only: a policy measured outside the distribution it was trained on)."""
    retrain = f"retrain with: skillchain train-skill {spec.skill} --ship"
    if card.skill != spec.skill:
        raise CheckpointError(f"{where}: a {card.skill} policy, not a {spec.skill} one")
    if not off_spec and card.spec_hash != spec.env_hash():
        raise CheckpointError(
            f"{where}: trained for a different {spec.skill} spec (hash {card.spec_hash}, current "
            f"{spec.env_hash()}); {retrain}"
        )
    for name, space in (("observation", env.observation_space), ("action", env.action_space)):
        if getattr(card, f"{name}_space") != repr(space):
            raise CheckpointError(
                f"{where}: {name} space {getattr(card, f'{name}_space')} does not match the env's "
                f"{space!r}; {retrain}"
            )


def load_policy(
    folder: Path, spec: SkillSpec, env: Spaces | gym.Env[Any, Any], *, off_spec: bool = False
) -> tuple[ActingModel, Card]:
    """Loads a policy to act with, after checking its card against ``spec`` and ``env``
    (``off_spec``: see :func:`check_compatible`).

    Raises:
        CheckpointError: Missing, corrupt or incompatible policy, with the command to fix it.
    """
    policy = folder / POLICY_FILE
    if not policy.exists():
        raise CheckpointError(
            f"no trained policy at {policy}; train one with: skillchain train-skill {spec.skill} --ship"
        )
    card = read_card(folder)
    check_compatible(card, spec, policy, env, off_spec=off_spec)
    return load_acting_model(policy), card


def library_actor(skill: str, library: Path = LIBRARY) -> Actor:
    """The shipped policy of ``skill`` as an actor, checked against ``skills/<skill>.yaml`` (a
    scripted skill's oracle: it ships none).

    Raises:
        CheckpointError: If the policy is missing or does not match its spec.
    """
    if SKILLS.get(skill).scripted:
        return oracle_actor  # nothing was learned: the scripted controller is the policy
    spec, _ = resolve_skill_spec(skill)
    obs, act = skill_spaces(SKILLS.get(skill), spec.train.her is not None)
    model, _ = load_policy(library / skill, spec, Spaces(obs, act))
    return policy_actor(model)


_RECORDED = {
    "chain_start": "HELD_OUT, predecessors from skills/library",
    "held_out": "HELD_OUT, re-evaluated by eval-skill --record-held-out",
}


def check_recordable(
    skill: str, field: Literal["chain_start", "held_out"], episodes: int, library: Path = LIBRARY
) -> Card:
    """The card of the shipped ``skill``, if an evaluation of ``episodes`` may be recorded in
    its ``field``: at least as many episodes as the card's own evaluation of that kind (for a
    first chain-start result, as its held-out one).

    Raises:
        CheckpointError: Too few episodes, naming both counts; or no card.
    """
    card = read_card(library / skill)
    recorded = getattr(card, field) or card.held_out
    if episodes < recorded.episodes:
        raise CheckpointError(
            f"--record-{field.replace('_', '-')}: {episodes} episodes, but {library / skill / CARD_FILE} "
            f"records {recorded.episodes}; evaluate at least as many (--episodes {recorded.episodes})"
        )
    return card


def record_eval(
    skill: str,
    result: SkillEvalResult,
    field: Literal["chain_start", "held_out"],
    library: Path = LIBRARY,
) -> Path:
    """Writes an evaluation of the shipped ``skill`` into its card (the card it replaces is kept
    as ``card.prev.json``).

    Args:
        skill: The skill.
        result: An evaluation of the library policy.
        field: ``chain_start`` (started from its shipped predecessors' terminal states) or
            ``held_out`` (its own start distribution, re-measured after e.g. a fix to the
            simulator or a rebuilt start bank changed what the training-time one measured).
        library: The library folder.

    Raises:
        CheckpointError: ``result`` has fewer episodes than the card's own evaluation of that
            kind (a card records no weaker measurement than the one it holds).
    """
    folder = library / skill
    card = check_recordable(skill, field, result.episodes, library)
    held = HeldOut.from_result(result, _RECORDED[field])
    card.model_copy(update={field: held}).write(folder)
    return folder / CARD_FILE


def ship(run_dir: Path, name: str, library: Path = LIBRARY) -> Path:
    """Copies a finished run's ``policy.zip`` and ``card.json`` (and video) into the library."""
    if not (run_dir / POLICY_FILE).exists() or not (run_dir / CARD_FILE).exists():
        raise CheckpointError(f"{run_dir} holds no finished run (policy.zip + card.json); finish it first")
    dest = library / name
    dest.mkdir(parents=True, exist_ok=True)
    if (dest / CARD_FILE).exists():
        copy_atomic(dest / CARD_FILE, dest / PREVIOUS_CARD_FILE)
    for f in (POLICY_FILE, "video.mp4", CARD_FILE):  # the card last: it vouches for the policy
        if (run_dir / f).exists():
            copy_atomic(run_dir / f, dest / f)
    return dest


def list_cards(library: Path = LIBRARY) -> list[Card]:
    """Cards of every policy in the library, by skill name."""
    return [read_card(d) for d in sorted(library.glob("*")) if (d / CARD_FILE).exists()]
