"""Curriculum specs (``curricula/<name>.yaml``): ALP-GMM, backward, reset-free.

One file holds one curriculum, told apart by its ``type:``. :func:`load_curriculum_spec` reports
the first problem as one line ``file:line:col: key: message``, pointing at the offending key.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal, NoReturn, get_args, get_origin

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field, RootModel, ValidationError, field_validator, model_validator
from pydantic_core import InitErrorDetails

import skillchain.skills  # noqa: F401  (registers the skills)
from skillchain.curricula.alp_gmm import ALPGMMTeacher, scale_return
from skillchain.curricula.backward import BackwardSchedule
from skillchain.errors import CurriculumError, SpecError
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.paths import TASKS_DIR, repo_path
from skillchain.registry import Registry
from skillchain.skills.base import SKILLS, SkillParams
from skillchain.skills.reset import RESET_ORACLES
from skillchain.skills.spec import TrainSpec
from skillchain.specio import (
    FrozenModel,
    Loc,
    LocatedError,
    format_validation_error,
    load_spec,
    plain,
    read_yaml,
    unknown_key_hint,
)

ID_PATTERN = r"^[a-z][a-z0-9_]*$"
_PARAM_RX = re.compile(r"^skill\.(?P<field>[a-z_][a-z0-9_]*)(\.(?P<index>[0-9]+))?$")
START_SUBTASK = "start.subtask"


class TaskParam(FrozenModel):
    """One dimension of the ALP-GMM task space.

    Attributes:
        name: ``skill.<param>`` overrides a scalar parameter of the trained skill,
            ``skill.<param>.<i>`` component ``i`` of a vector parameter, ``start.subtask`` the
            index of the subtask an episode starts at (rounded down by the caller).
        low: Lowest value.
        high: Highest value (``> low``).
    """

    name: str
    low: float = Field(allow_inf_nan=False)
    high: float = Field(allow_inf_nan=False)

    @field_validator("name")
    @classmethod
    def _known_form(cls, v: str) -> str:
        if v != START_SUBTASK and _PARAM_RX.match(v) is None:
            raise ValueError(f"a task dimension is skill.<param>, skill.<param>.<index> or {START_SUBTASK}")
        return v

    @model_validator(mode="after")
    def _ordered(self) -> TaskParam:
        if not self.low < self.high:
            raise LocatedError(("high",), f"high must be > low (got low={self.low}, high={self.high})")
        return self

    @property
    def skill_field(self) -> tuple[str, int | None] | None:
        """``(param, component index or None)`` for a ``skill.*`` dimension, else ``None``."""
        m = _PARAM_RX.match(self.name)
        if m is None:
            return None
        index = m.group("index")
        return m.group("field"), None if index is None else int(index)


def _field_kind(model: type[SkillParams], field: str, index: int | None) -> str | None:
    """Why ``field``/``index`` cannot be a task dimension of ``model``, or ``None`` if it can."""
    info = model.model_fields.get(field)
    if info is None:
        return f"has no parameter {field!r} (parameters: {', '.join(model.model_fields)})"
    ann = info.annotation
    # Task values are continuous, so only float parameters (an int one would reject most).
    if index is None:
        if ann is float:
            return None
        if get_origin(ann) is tuple:
            return f"parameter {field!r} is a vector; name one component, e.g. skill.{field}.0"
        return f"parameter {field!r} is not a float"
    if get_origin(ann) is tuple:
        args = get_args(ann)
        if index >= len(args):
            return f"parameter {field!r} has {len(args)} components (index {index} is out of range)"
        if args[index] is float:
            return None
    return f"parameter {field!r} is not a vector of floats"


def _rejected(model: type[SkillParams], field: str, value: float) -> str | None:
    """The skill's own complaint about ``field = value`` (its field constraints), if any."""
    try:
        model.model_validate({field: value})
    except ValidationError as exc:
        own = [e for e in exc.errors() if tuple(e["loc"][:1]) == (field,)]
        return own[0]["msg"] if own else None
    return None


class AlpGmmSpec(FrozenModel):
    """An ALP-GMM teacher over continuous task parameters (see :mod:`.alp_gmm`).

    Attributes:
        type: ``alp_gmm``.
        description: Free text.
        skill: The trained skill whose parameters ``skill.*`` dimensions override.
        params: The task dimensions.
        fit_rate: Episodes between mixture fits (also the uniform bootstrap and the rows fitted).
        random_fraction: Share of uniform tasks after the bootstrap.
        k_min: Fewest mixture components tried.
        k_max: Most mixture components tried.
        alp_min_history: Previous episodes needed before ALP is computed.
        reward: What the teacher learns from: episode ``success`` (0/1), or the ``return``
            scaled from ``[return_low, return_high]`` to ``[0, 1]``.
        return_low: Return mapped to 0 (``reward: return`` only).
        return_high: Return mapped to 1.
    """

    type: Literal["alp_gmm"]
    description: str = ""
    skill: str | None = None
    params: tuple[TaskParam, ...]  # emptiness checked below: min_length would add a 2nd error
    fit_rate: int = Field(250, gt=0)
    random_fraction: float = Field(0.2, ge=0.0, le=1.0)
    k_min: int = Field(2, ge=1)
    k_max: int = Field(10, ge=1)
    alp_min_history: int = Field(6, ge=1)
    reward: Literal["success", "return"] = "success"
    return_low: float | None = Field(None, allow_inf_nan=False)
    return_high: float | None = Field(None, allow_inf_nan=False)

    @model_validator(mode="after")
    def _consistent(self) -> AlpGmmSpec:
        if not self.params:
            raise LocatedError(("params",), "needs at least one task dimension")
        if self.k_max > self.fit_rate:
            raise LocatedError(
                ("k_max",), f"k_max ({self.k_max}) cannot exceed fit_rate ({self.fit_rate}), the rows fitted"
            )
        if self.reward == "return":
            if self.return_low is None or self.return_high is None:
                raise LocatedError(("reward",), "reward: return needs return_low and return_high")
            if not self.return_low < self.return_high:
                raise LocatedError(("return_high",), "return_high must be > return_low")
        elif self.return_low is not None or self.return_high is not None:
            key = "return_low" if self.return_low is not None else "return_high"
            raise LocatedError((key,), "return_low/return_high apply to reward: return only")
        if self.skill is not None and self.skill not in SKILLS:
            raise LocatedError(("skill",), SKILLS.unknown_message(self.skill))
        seen: set[str] = set()
        for i, p in enumerate(self.params):
            if p.name in seen:
                raise LocatedError(("params", i, "name"), f"task dimension {p.name!r} is listed twice")
            seen.add(p.name)
            target = p.skill_field
            if target is None:  # start.subtask
                if p.low < 0:
                    raise LocatedError(("params", i, "low"), "start.subtask is an index: low must be >= 0")
                continue
            if self.skill is None:
                raise LocatedError(("params", i, "name"), f"{p.name} needs skill: (the skill it overrides)")
            params_model = SKILLS.get(self.skill).params_model
            problem = _field_kind(params_model, *target)
            if problem is not None:
                raise LocatedError(("params", i, "name"), f"skill {self.skill!r} {problem}")
            field, index = target
            if index is None:  # both ends must be values the skill accepts (e.g. tolerance > 0)
                for end, value in (("low", p.low), ("high", p.high)):
                    message = _rejected(params_model, field, value)
                    if message is not None:
                        raise LocatedError(("params", i, end), f"{p.name} = {value}: {message}")
        return self

    @property
    def names(self) -> tuple[str, ...]:
        """The task dimensions' names."""
        return tuple(p.name for p in self.params)

    def teacher(self, rng: np.random.Generator | int) -> ALPGMMTeacher:
        """The teacher this spec describes."""
        return ALPGMMTeacher(
            [p.low for p in self.params],
            [p.high for p in self.params],
            rng,
            fit_rate=self.fit_rate,
            random_fraction=self.random_fraction,
            k_min=self.k_min,
            k_max=self.k_max,
            alp_min_history=self.alp_min_history,
        )

    def teacher_reward(self, success: bool, episode_return: float) -> float:
        """The ``[0, 1]`` reward given to the teacher for an episode."""
        if self.reward == "success":
            return float(bool(success))
        assert self.return_low is not None and self.return_high is not None
        return scale_return(episode_return, self.return_low, self.return_high)

    def named(self, task: ArrayLike) -> dict[str, float]:
        """A task vector as ``{dimension name: value}``.

        Raises:
            CurriculumError: If the vector's length differs from the number of dimensions.
        """
        values = np.asarray(task, dtype=np.float64).reshape(-1)
        if values.size != len(self.params):
            raise CurriculumError(f"expected {len(self.params)} task values, got {values.size}")
        return {p.name: float(v) for p, v in zip(self.params, values, strict=True)}

    def skill_params(self, task: ArrayLike, params: Mapping[str, Any]) -> dict[str, Any]:
        """The skill's ``params`` mapping with this task's ``skill.*`` values applied.

        A vector component replaces one entry of the vector given in ``params`` (or of the
        parameter's default).

        Args:
            task: The task vector (raw units).
            params: The skill's own parameters (from its spec).

        Raises:
            CurriculumError: If the spec names no skill but has ``skill.*`` dimensions.
        """
        out = dict(params)
        for p, value in zip(self.params, self.named(task).values(), strict=True):
            target = p.skill_field
            if target is None:
                continue
            if self.skill is None:  # the validator forbids this; kept for hand-built specs
                raise CurriculumError(f"{p.name} needs the spec's skill:")
            field, index = target
            if index is None:
                out[field] = value
                continue
            base = out.get(field, SKILLS.get(self.skill).params_model.model_fields[field].default)
            vector = list(base)
            vector[index] = value
            out[field] = vector
        return out


class BackwardSpec(FrozenModel):
    """A backward curriculum over a task's subtasks (see :mod:`.backward`).

    Attributes:
        type: ``backward``.
        description: Free text.
        task: The task (``tasks/<task>.yaml``) whose subtasks are the stages.
        stages: Subtask ids an episode may start at, in task order; default: every subtask.
        window: Episodes at the current stage over which success is measured.
        threshold: Success over a full window that moves the start one stage earlier.
        window_kind: ``block`` (judge and clear every ``window`` episodes) or ``sliding``.
        replay_fraction: Share of episodes started at a later, already mastered stage.
        regress_below: Success over a full window below which the start moves one stage later
            again; ``null``: never.
        source: What plays the subtasks before the start: ``oracle`` or learned ``skills``.
        bank_size: Start states kept per stage, reused instead of replaying the earlier
            subtasks every episode; 0: replay every episode.
        order_from: An evaluation JSON (``skillchain evaluate … --json``, repository-relative)
            whose successful episodes give the order the subtasks are played in before a stage
            (:mod:`~skillchain.curricula.recorded`), for a goal-only task whose file order
            means nothing; default: the task's order.
        agreement: Share of the recorded successes that must share the order so far.
        stage_at: Where the stages are when ``stages`` is not given: ``subtask`` (every
            subtask of the order) or ``object`` (every subtask of the last object's run in the
            order, and the first subtask of each earlier object's run).
    """

    type: Literal["backward"]
    description: str = ""
    task: str = Field(pattern=ID_PATTERN)
    stages: tuple[Annotated[str, Field(pattern=ID_PATTERN)], ...] | None = Field(None, min_length=1)
    window: int = Field(50, gt=0)
    threshold: float = Field(0.8, ge=0.0, le=1.0)
    window_kind: Literal["block", "sliding"] = "block"
    replay_fraction: float = Field(0.2, ge=0.0, le=1.0)
    regress_below: float | None = Field(None, ge=0.0, le=1.0)
    source: Literal["oracle", "skills"] = "oracle"
    bank_size: int = Field(100, ge=0)
    order_from: str | None = None
    agreement: float = Field(0.8, gt=0.0, le=1.0)
    stage_at: Literal["subtask", "object"] = "subtask"

    def play_order(self, task: TaskSpec) -> list[str]:
        """The order the subtasks are played in before a stage: recorded (``order_from``) or
        the task's.

        Raises:
            CurriculumError: The recorded evaluation is unreadable, of another task, or holds
                no success.
        """
        from skillchain.curricula.recorded import recorded_order

        ids = [s.id for s in task.subtasks]
        if self.order_from is None:
            return ids
        return recorded_order(repo_path(self.order_from), self.agreement, ids)

    @model_validator(mode="after")
    def _consistent(self) -> BackwardSpec:
        if self.regress_below is not None and self.regress_below >= self.threshold:
            raise LocatedError(("regress_below",), "regress_below must be < threshold")
        if self.stages is not None and self.stage_at != "subtask":
            raise LocatedError(("stage_at",), "give either stages: or stage_at:, not both")
        if self.stages is not None:
            seen: set[str] = set()
            for i, s in enumerate(self.stages):
                if s in seen:
                    raise LocatedError(("stages", i), f"stage {s!r} is listed twice")
                seen.add(s)
        return self

    def schedule(self, rng: np.random.Generator | int, n_stages: int | None = None) -> BackwardSchedule:
        """The schedule this spec describes.

        Args:
            rng: Its generator (or seed).
            n_stages: Number of stages; default: the length of ``stages``.

        Raises:
            CurriculumError: If neither ``stages`` nor ``n_stages`` gives the number, or they differ.
        """
        if n_stages is None:
            if self.stages is None:
                raise CurriculumError("stages: is not set, so the number of stages must be given")
            n_stages = len(self.stages)
        elif self.stages is not None and n_stages != len(self.stages):
            raise CurriculumError(f"the spec lists {len(self.stages)} stages, not {n_stages}")
        return BackwardSchedule(
            n_stages,
            self.window,
            self.threshold,
            self.window_kind,
            self.replay_fraction,
            self.regress_below,
            rng=rng,
        )


class ResetFreeSpec(FrozenModel):
    """A forward/reset policy pair trained without hard resets (Leave No Trace, MEDAL).

    Attributes:
        type: ``reset_free``.
        description: Free text.
        forward_skill: The skill learnt.
        reset_skill: The policy that undoes it (its own spec/policy name).
        switch_every: Steps after which control passes to the other policy (or on success).
        q_min_fraction: The reset policy's Q below ``q_min = -(1 - q_min_fraction) * reset_horizon``
            aborts the forward policy (reset reward in [-1, 0]).
        reset_horizon: ``T``, the reset policy's episode length.
        reset_oracle: A scripted reset demonstrator (a name in
            :data:`skillchain.skills.reset.RESET_ORACLES`), or None.
        reset_demos: Demonstrated reset attempts (each after a noisy forward-oracle episode) put
            in the reset policy's replay buffer before training, followed by behaviour cloning,
            as the forward policy is warm-started; 0 learns the reset policy from scratch.
        reset_demo_noise: Std of the Gaussian noise on the demonstrators' actions.
        reset_tolerance: The scene is reset when the grip site and every object are within this
            distance (m) of an initial state's ...
        reset_joint_tolerance: ... and every articulation joint within this (m or rad).
        reset_reward_scale: The reset reward is ``-tanh(distance / scale)``, the distance to the
            nearest initial state in tolerance units (each joint's difference over
            ``reset_joint_tolerance``, each position's over ``reset_tolerance``).
        share_data: Also store the reset policy's transitions in the forward policy's replay
            buffer, relabelled with the forward reward (SAC is off-policy), so that it learns
            from as many transitions as an episodic learner. Not the other way round: given the
            forward steps too, the reset critic learnt that an open drawer is far from a reset
            (Q below q_min), and Leave No Trace aborted most forward episodes.
        forward_train: Overrides of the forward skill's ``train:`` settings, for both modes
            (``sac:`` merges key by key), e.g. ``{critic_warmup: 2500, select: best}``.
    """

    type: Literal["reset_free"]
    description: str = ""
    forward_skill: str
    reset_skill: str = Field(pattern=ID_PATTERN)
    switch_every: int = Field(300, gt=0)
    q_min_fraction: float = Field(0.3, ge=0.0, le=1.0)
    reset_horizon: int = Field(gt=0)
    reset_oracle: str | None = None
    reset_demos: int = Field(0, ge=0)
    reset_demo_noise: float = Field(0.2, ge=0.0)
    reset_tolerance: float = Field(0.05, gt=0.0)
    reset_joint_tolerance: float = Field(0.01, gt=0.0)
    reset_reward_scale: float = Field(3.0, gt=0.0)
    share_data: bool = False
    forward_train: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _known_skill(self) -> ResetFreeSpec:
        for key in self.forward_train:
            if key not in TrainSpec.model_fields:
                hint = unknown_key_hint(key, list(TrainSpec.model_fields))
                raise LocatedError(("forward_train", key), f"unknown train setting {key!r}; {hint}")

        if self.forward_skill not in SKILLS:
            raise LocatedError(("forward_skill",), SKILLS.unknown_message(self.forward_skill))
        if self.reset_oracle is not None and self.reset_oracle not in RESET_ORACLES:
            known = ", ".join(sorted(RESET_ORACLES))
            raise LocatedError(
                ("reset_oracle",), f"unknown reset oracle {self.reset_oracle!r} (known: {known})"
            )
        if self.reset_demos and self.reset_oracle is None:
            raise LocatedError(("reset_demos",), "reset_demos needs a reset_oracle to demonstrate them")
        return self

    def forward_train_for(self, base: TrainSpec) -> TrainSpec:
        """The forward skill's train settings ``base`` with :attr:`forward_train` applied.

        Raises:
            pydantic.ValidationError: If an override's value is invalid.
        """
        merged = base.model_dump()
        for key, value in self.forward_train.items():
            if isinstance(value, dict) and isinstance(merged.get(key), dict):
                merged[key] = {**merged[key], **value}
            else:
                merged[key] = value
        return TrainSpec.model_validate(merged)

    @property
    def q_min(self) -> float:
        """The abort threshold on the reset policy's undiscounted Q value (Leave No Trace's
        ``-(1 - fraction) * T``)."""
        return self.q_min_for(1.0)

    def q_min_for(self, gamma: float) -> float:
        """The abort threshold for a reset critic discounting with ``gamma``: the same fraction
        of the worst return it can report, ``-sum(gamma^t, t < T)`` (with gamma 0.95 and T = 100
        that is -19.9, so the undiscounted -70 would never fire)."""
        worst = (
            float(self.reset_horizon) if gamma >= 1.0 else (1.0 - gamma**self.reset_horizon) / (1.0 - gamma)
        )
        return -(1.0 - self.q_min_fraction) * worst


CurriculumSpec = Annotated[AlpGmmSpec | BackwardSpec | ResetFreeSpec, Field(discriminator="type")]
"""Any curriculum spec, told apart by its ``type``."""

_MODELS: dict[str, type[FrozenModel]] = {
    "alp_gmm": AlpGmmSpec,
    "backward": BackwardSpec,
    "reset_free": ResetFreeSpec,
}


class _CurriculumFile(RootModel[CurriculumSpec]):
    """A whole curriculum file."""


def _describe(exc: ValidationError, data: Any, path: Path, marks: dict[Loc, tuple[int, int]]) -> str:
    """Words a failed validation of a curriculum file as ``file:line:col: key: message``."""
    kind = data.get("type") if isinstance(data, dict) else None
    model = _MODELS.get(kind) if isinstance(kind, str) else None
    if model is None:
        types: Registry[type[FrozenModel]] = Registry("curriculum type")
        for name, m in _MODELS.items():
            types.add(name, m)
        if kind is None:
            message = f"required key is missing (one of {', '.join(_MODELS)})"
            details: list[InitErrorDetails] = [{"type": plain(message), "loc": ("type",), "input": {}}]
        else:
            details = [{"type": plain(types.unknown_message(str(kind))), "loc": ("type",), "input": {}}]
        return format_validation_error(
            ValidationError.from_exception_data("CurriculumSpec", details), path, marks, FrozenModel
        )
    try:  # validate against the one model the file names, so locations carry no union tag
        model.model_validate(data)
    except ValidationError as inner:
        return format_validation_error(inner, path, marks, model)
    return format_validation_error(exc, path, marks, model)  # not reached: the union agrees


def load_curriculum_spec(path: str | Path) -> AlpGmmSpec | BackwardSpec | ResetFreeSpec:
    """Reads and validates a curriculum spec.

    Raises:
        SpecError: Naming file, line and key of the first problem.
    """
    return load_spec(path, _CurriculumFile, _describe).root


def check_backward_references(spec: BackwardSpec, path: Path, task: TaskSpec | None = None) -> TaskSpec:
    """Checks what a backward curriculum names: its task, and its stages as subtasks of that
    task in the task's order. With ``task`` (the one a run trains), the curriculum must be for
    it; without, its task is the shipped ``tasks/<task>.yaml``.

    Returns:
        The task.

    Raises:
        SpecError: Naming the curriculum's file, line and key, with close matches.
    """
    _, marks = read_yaml(path)

    def fail(loc: Loc, message: str) -> NoReturn:
        details: list[InitErrorDetails] = [{"type": plain(message), "loc": loc, "input": {}}]
        error = ValidationError.from_exception_data("BackwardSpec", details)
        raise SpecError(format_validation_error(error, path, marks, BackwardSpec))

    if task is None:
        known = sorted(p.stem for p in TASKS_DIR.glob("*.yaml"))
        if spec.task not in known:
            tasks: Registry[None] = Registry("task")
            for name in known:
                tasks.add(name, None)
            fail(("task",), f"{tasks.unknown_message(spec.task)} (in {TASKS_DIR})")
        task = load_task_spec(TASKS_DIR / f"{spec.task}.yaml")
    elif spec.task != task.name:
        fail(("task",), f"the curriculum is for task {spec.task!r}, not {task.name!r}")
    ids: Registry[None] = Registry("subtask")
    for sub in task.subtasks:
        ids.add(sub.id, None)
    try:
        order = spec.play_order(task)
    except CurriculumError as exc:
        fail(("order_from",), str(exc))
    whose = "the recorded order" if spec.order_from is not None else "the task's order"
    for i, stage in enumerate(spec.stages or ()):
        if stage not in ids:
            fail(("stages", i), f"{ids.unknown_message(stage)} in task {task.name!r}")
        if stage not in order:
            fail(("stages", i), f"stage {stage!r} is not in {whose} ({', '.join(order)})")
    positions = [order.index(s) for s in spec.stages or ()]
    if positions != sorted(positions):
        k = next(i for i in range(1, len(positions)) if positions[i] < positions[i - 1])
        fail(("stages", k), f"stages must follow {whose} ({', '.join(order)})")
    return task
