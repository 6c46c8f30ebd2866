"""The skill spec (``skills/<name>.yaml``): scene, start distribution, training recipe."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from skillchain.errors import SkillchainError, SpecError
from skillchain.paths import SKILLS_DIR
from skillchain.registry import Registry
from skillchain.sim.spec import HASH_EXCLUDE, SceneSpec
from skillchain.skills.base import SKILLS, SkillParams
from skillchain.specio import FrozenModel, format_validation_error, read_yaml, spec_hash


class SACSpec(FrozenModel):
    """SAC hyperparameters (passed to stable-baselines3)."""

    learning_rate: float = Field(3e-4, gt=0.0)
    buffer_size: int = Field(200_000, gt=0)
    batch_size: int = Field(256, gt=0)
    gamma: float = Field(0.95, gt=0.0, le=1.0)
    tau: float = Field(0.005, gt=0.0, le=1.0)
    learning_starts: int = Field(0, ge=0)
    train_freq: int = Field(1, gt=0)
    gradient_steps: int = Field(1, gt=0)
    ent_coef: str | float = "auto"
    net_arch: tuple[int, ...] = (256, 256)


class HERSpec(FrozenModel):
    """Hindsight experience replay (for goal skills)."""

    n_sampled_goal: int = Field(4, gt=0)
    goal_selection_strategy: Literal["future", "final", "episode"] = "future"


class TrainSpec(FrozenModel):
    """How ``train-skill`` trains the skill."""

    @model_validator(mode="after")
    def _bc_needs_demos(self) -> TrainSpec:
        if self.bc_weight > 0 and (self.demos == 0 or self.her is not None):
            raise ValueError("bc_weight > 0 needs demos > 0 and no her (DemoSAC keeps flat demos)")
        if self.dagger_rounds > 0 and self.bc_weight == 0:
            raise ValueError("dagger_rounds > 0 needs bc_weight > 0 (DemoSAC keeps the oracle's labels)")
        if self.n_envs > 1 and self.her is not None:
            raise ValueError("n_envs > 1 cannot be combined with her (HER relabels one env's episodes)")
        return self

    timesteps: int = Field(30_000, gt=0)
    seed: int = 0
    n_envs: int = Field(
        1,
        ge=1,
        description="envs collecting in parallel (SubprocVecEnv); sac.train_freq and "
        "sac.gradient_steps count vector steps of n_envs transitions each",
    )
    demos: int = Field(30, ge=0, description="oracle demonstration episodes put in the replay buffer")
    demo_noise: float = Field(0.3, ge=0.0, description="std of Gaussian noise on demo actions")
    bc_steps: int = Field(0, ge=0, description="BC actor + TD critic warm-start steps on the demos")
    bc_weight: float = Field(0.0, ge=0.0, description="Q-filtered BC weight in SAC's actor loss (DemoSAC)")
    dagger_rounds: int = Field(
        0,
        ge=0,
        description="after BC: rounds of running the clone and cloning the oracle's labels of its states",
    )
    dagger_episodes: int = Field(20, gt=0, description="policy episodes per DAgger round")
    dagger_bc_steps: int = Field(2_000, ge=0, description="BC + TD steps after each DAgger round")
    critic_warmup: int = Field(
        0, ge=0, description="first online updates that train only the critics (DemoSAC)"
    )
    q_normalize: bool = Field(False, description="divide the actor's Q term by its batch mean |Q| (DemoSAC)")
    her: HERSpec | None = None
    select: Literal["final", "best"] = Field(
        "final",
        description="which model is evaluated and shipped: the final one, or the one with the best "
        "validation success (ties: the later)",
    )
    sac: SACSpec = SACSpec()
    eval_every: int = Field(2_500, gt=0)
    eval_episodes: int = Field(20, gt=0)
    checkpoint_every: int = Field(5_000, gt=0)
    final_eval_episodes: int = Field(200, gt=0)


def _check_skill_name(cls: type, v: str) -> str:
    """Pydantic validator: ``v`` names a registered skill (else a did-you-mean message)."""
    if v not in SKILLS:
        raise ValueError(SKILLS.unknown_message(v))
    return v


class ChainStepSpec(FrozenModel):
    """A preceding skill run to termination to produce this skill's start state."""

    skill: str
    bind: dict[str, str]
    params: dict[str, Any] = Field(default_factory=dict)
    max_steps: int = Field(50, gt=0)

    _known_skill = field_validator("skill")(_check_skill_name)

    def parsed_params(self) -> SkillParams:
        """``params`` validated by the skill's parameter model."""
        return SKILLS.get(self.skill).params_model.model_validate(self.params)


class StartSpec(FrozenModel):
    """Where episodes start.

    ``scene``: the scene's own placement ranges and joint noise. ``chain``: from there, the
    ``chain`` of preceding skills is run to success (by their oracles in training, or by the
    library's policies for chain-start evaluation), and this skill starts where they end.
    ``bank``: a ``bank_fraction`` of episodes start from a snapshot drawn from the start-state
    bank ``bank`` (terminal states of the predecessors, made by ``skillchain bank``); the rest
    start as ``chain`` would. With ``type: chain``, ``chain_fraction`` < 1 runs the chain in that
    share of episodes only; the rest start as ``scene`` would (a skill whose usual start is the
    scene's, with some starts moved elsewhere first: ``reach`` from a hand held high).
    """

    type: Literal["scene", "chain", "bank"] = "scene"
    chain: tuple[ChainStepSpec, ...] = ()
    noise: float = Field(0.0, ge=0.0, description="std of noise on the preceding skills' actions")
    bank: str | None = None
    bank_fraction: float = Field(1.0, ge=0.0, le=1.0)
    chain_fraction: float = Field(1.0, gt=0.0, le=1.0)

    @model_validator(mode="after")
    def _consistent(self) -> StartSpec:
        if self.chain_fraction < 1.0 and self.type != "chain":
            raise ValueError("chain_fraction < 1 is for type: chain (a bank has bank_fraction)")
        if self.type == "chain" and not self.chain:
            raise ValueError("type: chain needs a non-empty chain:")
        if self.type == "scene" and (self.chain or self.bank):
            raise ValueError("type: scene takes neither chain: nor bank:")
        if self.type == "bank" and not self.bank:
            raise ValueError("type: bank needs bank: (a path made by 'skillchain bank SKILL')")
        if self.type == "bank" and self.bank_fraction < 1.0 and not self.chain:
            raise ValueError("bank_fraction < 1 needs a chain: for the other starts")
        return self


class SkillSpec(FrozenModel):
    """A skill and everything needed to train and evaluate it."""

    skill: str
    bind: dict[str, str]
    params: dict[str, Any] = Field(default_factory=dict)
    max_steps: int = Field(50, gt=0)
    scene: SceneSpec
    start: StartSpec = StartSpec()
    train: TrainSpec = TrainSpec()

    _known_skill = field_validator("skill")(_check_skill_name)

    @model_validator(mode="after")
    def _bindings(self) -> SkillSpec:
        steps = [("bind", self.skill, self.bind)]
        steps += [(f"start.chain[{i}].bind", c.skill, c.bind) for i, c in enumerate(self.start.chain)]
        for where, skill, bind in steps:
            try:
                SKILLS.get(skill).check_bindings(bind, self.scene)
            except (SkillchainError, ValueError) as exc:
                raise ValueError(f"{where}: {exc}") from None
        return self

    def parsed_params(self) -> SkillParams:
        """The ``params`` mapping validated by the skill's own parameter model."""
        return SKILLS.get(self.skill).params_model.model_validate(self.params)

    def scene_hash(self) -> str:
        """Hash of the scene alone (start-state banks are tied to it)."""
        return self.scene.content_hash()

    def env_hash(self) -> str:
        """Hash of everything that defines the skill's env (not the training recipe).

        A trained policy stays valid while this hash is unchanged. Fields left at their
        defaults are not hashed, so adding an optional field to the schema keeps old policies.
        """
        return spec_hash(self, exclude={"train": True, "scene": HASH_EXCLUDE})


def load_skill_spec(path: str | Path) -> SkillSpec:
    """Reads and validates a skill spec, including the skill's own ``params``.

    Raises:
        SpecError: Naming file, line and key of the first problem.
    """
    path = Path(path)
    data, marks = read_yaml(path)
    if not isinstance(data, dict):
        raise SpecError(f"{path}: expected a mapping at the top level")
    try:
        spec = SkillSpec.model_validate(data)
    except ValidationError as exc:
        raise SpecError(format_validation_error(exc, path, marks, SkillSpec)) from None
    sections: list[tuple[str, dict[str, Any], tuple[str | int, ...]]] = [
        (spec.skill, spec.params, ("params",))
    ]
    sections += [(c.skill, c.params, ("start", "chain", i, "params")) for i, c in enumerate(spec.start.chain)]
    for skill, params, prefix in sections:
        params_model = SKILLS.get(skill).params_model
        try:
            params_model.model_validate(params)
        except ValidationError as exc:
            raise SpecError(format_validation_error(exc, path, marks, params_model, prefix=prefix)) from None
    return spec


def resolve_skill_spec(name_or_path: str, skills_dir: Path = SKILLS_DIR) -> tuple[SkillSpec, Path]:
    """Finds a spec by skill name (``skills/<name>.yaml``) or by path.

    Raises:
        UnknownNameError: If a bare name has no spec file (suggesting close names).
    """
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return load_skill_spec(p), p
    candidate = skills_dir / f"{name_or_path}.yaml"
    if candidate.exists():
        # Report it as the user would type it (cards record this path) when under the cwd.
        shown = candidate.relative_to(Path.cwd()) if candidate.is_relative_to(Path.cwd()) else candidate
        return load_skill_spec(candidate), shown

    known: Registry[Path] = Registry("skill spec")
    for f in sorted(skills_dir.glob("*.yaml")):
        known.add(f.stem, f)
    known.get(name_or_path)  # raises with suggestions
    raise AssertionError("unreachable")
