"""Reset-free training of a forward skill with a learned reset policy (Leave No Trace).

Both policies are SAC, trained alternately in one scene that is never reset between them: the
forward policy works at its skill (e.g. ``open``) for up to ``switch_every`` steps or until it
succeeds, then the reset policy tries to bring the scene back to the initial-state distribution
(reward in [-1, 0] from the distance to the nearest initial state seen so far) for up to
``reset_horizon`` steps. Only when a reset attempt fails is the scene hard-reset, and that is
counted as an intervention. Leave No Trace's early abort (Eysenbach et al. 2018): before each
forward action the reset critic's Q for it is read; below ``q_min`` the forward policy is
stopped and the reset policy takes over. The episodic baseline (``mode="episodic"``) trains the
forward policy alone with a hard reset after every forward episode, at the same step budget.
With the spec's ``share_data``, the reset policy's transitions are also stored for the forward
policy, relabelled with the forward reward, so that it learns from as many transitions as an
episodic learner although half of the steps are the reset policy's.

``skillchain train-skill open --curriculum curricula/reset_free_open.yaml`` lands in
:func:`train_reset_free`. Its :class:`~skillchain.training.run.Run` folder holds ``config.json``
(what was asked), ``commands.txt``, ``eval.jsonl`` (one row per evaluation of the forward
policy: success, env steps, hard resets, aborts; also in ``tb/`` as ``curriculum/…``),
``checkpoints/step_<n>/`` (both policies, their replay buffers, the scene's physics, every
generator and counter; written atomically at the boundary between a reset and the next forward
episode) and, at the end, ``forward.zip`` (the final forward model, or with ``select: best`` the
one with the best validation success; the final one is also kept as ``forward_final.zip``),
``reset.zip`` and ``final.json``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np
from pydantic import ValidationError
from tqdm import tqdm

from skillchain.curricula.spec import ResetFreeSpec
from skillchain.errors import CheckpointError
from skillchain.seeding import Stream, seeds
from skillchain.sim.scene import Scene
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import policy_actor
from skillchain.skills.bank import StartBank
from skillchain.skills.base import SKILLS, Skill
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes
from skillchain.skills.reset import RESET_ORACLES, ResetGoal, state_features
from skillchain.skills.spec import SkillSpec
from skillchain.specio import FrozenModel
from skillchain.training.pretrain import pretrain_from_demos
from skillchain.training.run import Run
from skillchain.training.sac import make_model, warm_start

Mode = Literal["reset_free", "episodic"]
FINAL_FILE = "final.json"
TB_KEYS = (
    "success_rate",
    "hard_resets",
    "aborts",
    "forward_episodes",
    "forward_successes",
    "reset_attempts",
    "reset_successes",
)
"""Evaluation-row fields logged to tensorboard as ``curriculum/<key>``."""


def lnt_abort(q_reset: float, q_min: float) -> bool:
    """Leave No Trace's early abort: the reset critic says this action leads where the reset
    policy can no longer undo it (its value below ``q_min``)."""
    return q_reset < q_min


class _Spaces(gym.Env[np.ndarray, np.ndarray]):
    """Carries the spaces an SB3 model is built for; the trainer steps the scene itself."""

    def __init__(self, obs_dim: int, act_dim: int) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        raise NotImplementedError("stepped by ResetFreeTrainer")

    def step(self, action: np.ndarray) -> Any:
        raise NotImplementedError("stepped by ResetFreeTrainer")


@dataclass
class Counters:
    """What a run has done so far."""

    env_steps: int = 0
    hard_resets: int = 0
    forward_episodes: int = 0
    forward_successes: int = 0
    reset_attempts: int = 0
    reset_successes: int = 0
    aborts: int = 0
    curve: list[dict[str, Any]] = field(default_factory=list)


class ResetFreeTrainer:
    """Trains a forward skill reset-free (with its reset policy) or episodically.

    Args:
        skill_spec: The forward skill's spec (its scene, parameters and step budget).
        spec: The reset-free settings.
        mode: ``reset_free`` or ``episodic`` (the baseline).
        seed: Seed of the scene, the policies and the exploration.
        learning_starts: Steps of each policy before its first update.
        demos: Noisy oracle episodes of the forward skill put in its replay buffer (and DemoSAC's
            demo buffer) first, followed by the spec's ``train.bc_steps`` of behaviour cloning:
            the forward policy starts as ``train-skill`` starts it (the same in both modes; not
            counted in the step budget).
        reset_demos: Demonstrated reset attempts (None: the spec's ``reset_demos``; a resumed
            trainer passes 0, its buffers come from the checkpoint). Without any, the reset
            policy is plain SAC from scratch; with them it is warm-started like the forward one.
    """

    def __init__(
        self,
        skill_spec: SkillSpec,
        spec: ResetFreeSpec,
        mode: Mode,
        seed: int,
        learning_starts: int = 500,
        demos: int = 0,
        reset_demos: int | None = None,
    ) -> None:
        from stable_baselines3 import SAC
        from stable_baselines3.common.logger import configure

        self.skill_spec, self.spec, self.mode = skill_spec, spec, mode
        self.cls = SKILLS.get(skill_spec.skill)
        self.params = skill_spec.parsed_params()
        self.rng = np.random.default_rng(seed)
        self.scene = Scene(skill_spec.scene)
        self.goal = ResetGoal(spec.reset_tolerance, spec.reset_joint_tolerance, spec.reset_reward_scale)
        self.counters = Counters()
        self.learning_starts = learning_starts
        self.next_eval = 0  # env steps at which the forward policy is next evaluated
        state = self._hard_reset(count=False)
        self.forward = self._bind(state)
        feat = len(state_features(state))
        t = self.train_spec = spec.forward_train_for(skill_spec.train)
        # The forward policy learns as train-skill would teach it (the spec's SAC settings, and
        # DemoSAC's behaviour-cloning term with train.bc_weight); both modes share it.
        train = t.model_copy(update={"seed": seed, "her": None, "demos": demos})
        seeded = skill_spec.model_copy(update={"train": train})
        self.fwd_model = make_model(seeded, _Spaces(self.cls.obs_dim, self.cls.action_dim))
        reset_spaces = _Spaces(self.cls.obs_dim + feat, self.cls.action_dim)
        if spec.reset_demos and mode == "reset_free":
            # A demonstrated reset policy learns with the forward policy's recipe (DemoSAC).
            self.rst_model: Any = make_model(seeded, reset_spaces)
        else:
            self.rst_model = SAC(
                "MlpPolicy",
                reset_spaces,
                learning_starts=0,
                gamma=t.sac.gamma,
                ent_coef=t.sac.ent_coef,
                policy_kwargs={"net_arch": list(t.sac.net_arch)},
                seed=seed,
                device="cpu",
                verbose=0,
            )
        for m in (self.fwd_model, self.rst_model):
            m.set_logger(configure(None, []))
        self.q_min = spec.q_min_for(t.sac.gamma)  # the reset critic's Q is discounted
        if demos:
            demo_env = SkillEnv(seeded)
            warm_start(self.fwd_model, seeded, demo_env)
            demo_env.close()
        n_reset_demos = spec.reset_demos if reset_demos is None else reset_demos
        if n_reset_demos and mode == "reset_free":
            self._demonstrate_resets(n_reset_demos, spec.reset_demo_noise)
            pretrain_from_demos(self.rst_model, t.bc_steps, t.sac.batch_size)

    def _demonstrate_resets(self, attempts: int, noise: float) -> None:
        """Runs ``attempts`` rounds of a noisy forward-oracle episode (cut at a random length,
        so that resets start from a half-open drawer too) and a noisy reset-oracle attempt in
        the training scene, putting the reset transitions in the reset policy's replay and demo
        buffers. As with the forward policy's demonstrations, the steps are not counted in the
        budget; a failed demonstrated reset is a hard reset and is counted."""
        assert self.spec.reset_oracle is not None  # the spec's validator requires one
        oracle = RESET_ORACLES[self.spec.reset_oracle]
        model = self.rst_model
        buffers = [model.replay_buffer, model.make_demo_buffer(attempts * self.spec.reset_horizon)]
        state = self.scene.state
        for _ in range(attempts):
            skill = self.forward = self._bind(state)
            for _ in range(int(self.rng.integers(20, self.spec.switch_every + 1))):
                action = np.clip(
                    skill.oracle(state) + noise * self.rng.standard_normal(self.cls.action_dim), -1, 1
                )
                state = self.scene.step(skill.command(action, state))
                if skill.succeeded(state):
                    break
            obs, reached = self._reset_obs(state), self.goal.reached(state)
            for _ in range(self.spec.reset_horizon):
                if reached:
                    break
                action = oracle(skill, state, self.goal) + noise * self.rng.standard_normal(
                    self.cls.action_dim
                )
                action = np.clip(action, -1.0, 1.0).astype(np.float32)
                state, obs, reached = self._reset_step(obs, action, buffers)
            if not reached:
                state = self._hard_reset()

    # -- pieces ----------------------------------------------------------------------------

    def _bind(self, state: WorldState) -> Skill:
        return self.cls.for_episode(
            self.skill_spec.bind, self.params, self.skill_spec.max_steps, state, self.rng
        )

    def _hard_reset(self, count: bool = True) -> WorldState:
        state = self.scene.reset(self.rng)
        self.goal.add_initial(state)
        if count:
            self.counters.hard_resets += 1
        return state

    def _reset_obs(self, state: WorldState, offset: np.ndarray | None = None) -> np.ndarray:
        """The reset policy's observation: the forward skill's, then the goal offset (passed in
        when the caller has it already)."""
        offset = self.goal.offset(state) if offset is None else offset
        return np.concatenate([self.forward.observe(state), offset]).astype(np.float32)

    def reset_q(self, state: WorldState, action: np.ndarray) -> float:
        """The reset critic's (min of twin) Q for taking ``action`` in ``state``."""
        import torch as th

        obs = th.as_tensor(self._reset_obs(state)[None])
        act = th.as_tensor(np.asarray(action, dtype=np.float32)[None])
        with th.no_grad():
            qs = self.rst_model.critic(obs, act)
        return float(th.min(th.cat(qs, dim=1)).item())

    def _reset_critic_ready(self) -> bool:
        """LNT reads the reset critic once it has been trained on some data (reset-free only)."""
        buffer = self.rst_model.replay_buffer
        return self.mode == "reset_free" and buffer is not None and buffer.size() >= self.learning_starts

    @staticmethod
    def _act(model: Any, obs: np.ndarray) -> np.ndarray:
        action, _ = model.predict(obs, deterministic=False)
        return np.asarray(action, dtype=np.float32)

    def _update(self, model: Any) -> None:
        if model.replay_buffer.size() >= max(self.learning_starts, model.batch_size):
            model.train(gradient_steps=1, batch_size=model.batch_size)

    @staticmethod
    def _store(
        buffer: Any, obs: np.ndarray, nxt: np.ndarray, action: np.ndarray, reward: float, done: bool
    ) -> None:
        buffer.add(obs[None], nxt[None], action[None], np.array([reward]), np.array([done]), [{}])

    def _reset_step(
        self, obs: np.ndarray, action: np.ndarray, buffers: list[Any], share: bool = False
    ) -> tuple[WorldState, np.ndarray, bool]:
        """One step of a reset attempt from reset observation ``obs``: steps the scene and
        stores the transition in ``buffers`` (and, with ``share``, in the forward policy's
        buffer with the forward reward); returns the new state, its reset observation and
        whether the scene is back at an initial state (the goal is read once per step)."""
        state = self.scene.step(self.forward.command(action.astype(np.float64), self.scene.state))
        offset = self.goal.offset(state)
        nxt = self._reset_obs(state, offset)
        reached = self.goal.reached(state)
        for buffer in buffers:
            self._store(buffer, obs, nxt, action, self.goal.reward_at(offset), reached)
        if share:  # the reset observation starts with the forward one
            reward, terms = self.forward.reward(state)
            ended = "success" in terms or "failure" in terms
            n = self.cls.obs_dim
            self._store(self.fwd_model.replay_buffer, obs[:n], nxt[:n], action, reward, ended)
        return state, nxt, reached

    # -- phases ----------------------------------------------------------------------------

    def _forward_phase(self, budget: int) -> tuple[WorldState, int]:
        """Runs the forward policy; returns the state and the steps used."""
        state = self.scene.state
        skill = self.forward = self._bind(state)
        steps, limit = 0, min(self.spec.switch_every, skill.max_steps, budget)
        self.counters.forward_episodes += 1
        while steps < limit:
            obs = skill.observe(state)
            action = self._act(self.fwd_model, obs)
            if self._reset_critic_ready() and lnt_abort(self.reset_q(state, action), self.q_min):
                self.counters.aborts += 1
                break  # no `done`: the episode was cut short, not ended
            state = self.scene.step(skill.command(action.astype(np.float64), state))
            reward, terms = skill.reward(state)
            steps += 1
            ended = "success" in terms or "failure" in terms
            self._store(self.fwd_model.replay_buffer, obs, skill.observe(state), action, reward, ended)
            self._update(self.fwd_model)
            self._update(self.rst_model)
            if ended:
                self.counters.forward_successes += int("success" in terms)
                break
        return state, steps

    def _reset_phase(self, budget: int) -> tuple[WorldState, int]:
        """Runs the reset policy; a failed attempt ends in a counted hard reset."""
        state = self.scene.state
        steps, limit = 0, min(self.spec.reset_horizon, budget)
        self.counters.reset_attempts += 1
        obs, reached = self._reset_obs(state), self.goal.reached(state)
        while steps < limit and not reached:
            action = self._act(self.rst_model, obs)
            state, obs, reached = self._reset_step(
                obs, action, [self.rst_model.replay_buffer], share=self.spec.share_data
            )
            steps += 1
            self._update(self.rst_model)
            self._update(self.fwd_model)
        if reached:
            self.counters.reset_successes += 1
        elif steps >= self.spec.reset_horizon:  # a whole attempt failed (not the budget's end)
            state = self._hard_reset()
        return state, steps

    # -- the run ---------------------------------------------------------------------------

    def run(
        self,
        total_steps: int,
        eval_every: int,
        eval_episodes: int,
        log: Path | None = None,
        on_boundary: Callable[[ResetFreeTrainer], None] | None = None,
        on_eval: Callable[[dict[str, Any]], None] | None = None,
    ) -> Counters:
        """Trains until ``total_steps`` env steps (both policies' steps count; a resumed trainer
        continues its count), evaluating the forward policy from the skill's start distribution
        every ``eval_every`` steps.

        Args:
            total_steps: Env-step budget of the whole run.
            eval_every: Steps between evaluations of the forward policy.
            eval_episodes: Validation episodes per evaluation.
            log: JSON-lines file that gets one row per evaluation.
            on_boundary: Called between a reset (or hard reset) and the next forward episode,
                where the trainer's state is complete without the running episode: the place
                to checkpoint (:meth:`write_files`, :meth:`state_dict`).
            on_eval: Called with each evaluation's row (``step``, ``success_rate``, counters),
                while :attr:`fwd_model` is the evaluated model.
        """
        while self.counters.env_steps < total_steps:
            if self.counters.env_steps >= self.next_eval:
                self._evaluate(eval_episodes, log, on_eval)
                self.next_eval += eval_every
            left = total_steps - self.counters.env_steps
            _, used = self._forward_phase(left)
            self.counters.env_steps += used
            left = total_steps - self.counters.env_steps
            if self.mode == "episodic" or left <= 0:
                if left > 0:
                    self._hard_reset()
            else:
                _, used = self._reset_phase(left)
                self.counters.env_steps += used
            if on_boundary is not None:
                on_boundary(self)
        if not self.counters.curve or self.counters.curve[-1]["env_steps"] != self.counters.env_steps:
            self._evaluate(eval_episodes, log, on_eval)
        return self.counters

    # -- checkpoints -----------------------------------------------------------------------

    def write_files(self, folder: Path) -> None:
        """Writes both policies, their replay buffers, the scene's physics and torch's
        generator into ``folder`` (the rest is :meth:`state_dict`)."""
        import torch as th
        from stable_baselines3.common.save_util import save_to_pkl

        for name, model in (("forward", self.fwd_model), ("reset", self.rst_model)):
            model.save(folder / f"{name}.zip")
            model.save_replay_buffer(folder / f"{name}_buffer.pkl")
            if getattr(model, "demo_buffer", None) is not None:
                save_to_pkl(folder / f"{name}_demo_buffer.pkl", model.demo_buffer)
        scene = StartBank((self.scene.snapshot(),), self.skill_spec.scene_hash(), "reset_free")
        scene.save(folder / "scene.npz")
        np.save(folder / "torch_rng.npy", th.get_rng_state().numpy())

    def state_dict(self) -> dict[str, Any]:
        """The JSON-able rest of the trainer: counters and curve, generator, goal set, next
        evaluation."""
        return {
            "mode": self.mode,
            "counters": asdict(self.counters),
            "rng": self.rng.bit_generator.state,
            "goal": [g.tolist() for g in self.goal.initial],
            "next_eval": self.next_eval,
        }

    def load(self, folder: Path, state: dict[str, Any]) -> None:
        """Restores what :meth:`write_files` and :meth:`state_dict` saved, into a trainer built
        with the same specs.

        Raises:
            CheckpointError: If the checkpoint is of the other mode or its files are damaged.
        """
        import torch as th
        from stable_baselines3.common.logger import configure
        from stable_baselines3.common.save_util import load_from_pkl

        if state["mode"] != self.mode:
            raise CheckpointError(f"{folder}: a {state['mode']} checkpoint, not {self.mode}")
        models = []
        for name, like in (("forward", self.fwd_model), ("reset", self.rst_model)):
            model = type(like).load(folder / f"{name}.zip", env=like.get_env(), device="cpu")
            model.load_replay_buffer(folder / f"{name}_buffer.pkl")
            if (folder / f"{name}_demo_buffer.pkl").exists():
                model.demo_buffer = load_from_pkl(folder / f"{name}_demo_buffer.pkl")
            model.set_logger(configure(None, []))
            models.append(model)
        self.fwd_model, self.rst_model = models
        snap = StartBank.load(folder / "scene.npz", self.skill_spec.scene_hash()).snapshots[0]
        state_now = self.scene.restore(snap)
        self.forward = self._bind(state_now)
        th.set_rng_state(th.from_numpy(np.load(folder / "torch_rng.npy")))
        self.counters = Counters(**state["counters"])
        self.rng.bit_generator.state = state["rng"]
        self.goal.initial = [np.asarray(g, dtype=np.float64) for g in state["goal"]]
        self.next_eval = int(state["next_eval"])

    def _evaluate(
        self, episodes: int, log: Path | None, on_eval: Callable[[dict[str, Any]], None] | None
    ) -> None:

        env = getattr(self, "_eval_env", None) or SkillEnv(self.skill_spec)
        self._eval_env = env
        res = run_episodes(
            env, policy_actor(self.fwd_model), seeds(Stream.VALIDATION, 0, episodes), name="fwd", seed=0
        )
        row = {
            "step": self.counters.env_steps,
            "success_rate": res.success_rate,
            **{k: v for k, v in asdict(self.counters).items() if k != "curve"},
        }
        self.counters.curve.append(row)
        if log is not None:
            with open(log, "a") as f:
                f.write(json.dumps(row) + "\n")
        if on_eval is not None:
            on_eval(row)


class ResetFreeRunConfig(FrozenModel):
    """A reset-free run's config, kept as ``config.json``: the mode, seed, demonstrations and
    the reset-free settings."""

    file_name: ClassVar[str] = "config.json"

    mode: Mode
    seed: int
    demos: int
    spec: ResetFreeSpec

    def dump(self) -> str:
        return json.dumps(self.model_dump(mode="json"), indent=2) + "\n"

    @classmethod
    def parse(cls, path: Path) -> ResetFreeRunConfig:
        try:
            return cls.model_validate(json.loads(path.read_text()))
        except (ValueError, ValidationError) as exc:
            raise CheckpointError(f"{path}: unreadable run config ({str(exc).splitlines()[0]})") from None


def train_reset_free(
    skill_spec: SkillSpec,
    spec: ResetFreeSpec | None,
    run_dir: Path,
    *,
    steps: int,
    mode: Mode = "reset_free",
    seed: int = 0,
    demos: int = 30,
    resume: bool = False,
    checkpoint_every: int = 2_500,
    eval_every: int = 2_500,
    eval_episodes: int = 10,
    progress: bool = True,
    command: str = "train_reset_free() from Python",
    force: bool = False,
) -> Counters:
    """Trains (or continues) a reset-free or episodic run of ``spec``'s forward skill.

    Args:
        skill_spec: The forward skill's spec.
        spec: The reset-free settings (None with ``resume``: the run's own, kept in its
            ``config.json``).
        run_dir: The run folder.
        steps: Env-step budget of the whole run; with ``resume`` it may extend it.
        mode: ``reset_free`` or ``episodic`` (the baseline).
        seed: Seed of the scene, the policies and the exploration (a resume keeps the run's).
        demos: Oracle demonstration episodes of the forward skill (not counted in ``steps``).
        resume: Continue from the newest loadable checkpoint in ``run_dir``.
        checkpoint_every: Env steps between checkpoints.
        eval_every: Env steps between evaluations of the forward policy.
        eval_episodes: Validation episodes per evaluation.
        progress: Show a progress bar over env steps.
        command: How the run was invoked (the CLI passes its command line).
        force: Take over the run folder's lock left by another host.

    Returns:
        The run's counters, with its evaluation curve.

    Raises:
        CheckpointError: ``resume`` with nothing to resume, or a fresh start in a used folder.
    """
    import torch
    from stable_baselines3.common.logger import configure

    torch.set_num_threads(1)  # small networks: one thread is faster (measured for SAC skills)
    hint = f"skillchain train-skill {skill_spec.skill} --curriculum CURRICULUM --run-dir {run_dir}"
    if resume:
        run, config = Run.resume(
            run_dir, ResetFreeRunConfig, command=command, hint=hint, kind="reset-free", force=force
        )
        seed, mode = config.seed, config.mode
        trainer = ResetFreeTrainer(skill_spec, config.spec, mode, seed, demos=0, reset_demos=0)
        run.load(lambda ckpt: trainer.load(ckpt.path, ckpt.state))
        run.say_resumed(f" of {steps}")
    else:
        if spec is None:
            raise CheckpointError(f"{run_dir}: a new reset-free run needs its curriculum spec")
        config = ResetFreeRunConfig(mode=mode, seed=seed, demos=demos, spec=spec)
        run = Run.create(run_dir, config, command=command, hint=hint, force=force)
        trainer = ResetFreeTrainer(skill_spec, spec, mode, seed, demos=demos)

    # `select: best` (in the forward skill's train settings or the spec's forward_train) ships
    # the forward model with the best validation success, as train-skill does.
    best = run.best_model(trainer.fwd_model) if trainer.train_spec.select == "best" else None
    tb = configure(str(run.tensorboard_dir), ["tensorboard"])

    def on_eval(row: dict[str, Any]) -> None:
        # The pair's decisions and their outcome, as the other curricula log theirs.
        for key in TB_KEYS:
            tb.record(f"curriculum/{key}", row[key])
        tb.dump(int(row["step"]))
        if best is not None:
            best.offer(row)

    last = [trainer.counters.env_steps]
    bar = tqdm(total=steps, initial=trainer.counters.env_steps, unit="step", disable=not progress)

    def boundary(t: ResetFreeTrainer) -> None:
        bar.update(t.counters.env_steps - bar.n)
        bar.set_postfix(hard_resets=t.counters.hard_resets, success=_last_success(t))
        if t.counters.env_steps - last[0] >= checkpoint_every:
            run.save(t.counters.env_steps, t.write_files, t.state_dict())
            last[0] = t.counters.env_steps

    counters = trainer.run(
        steps,
        eval_every,
        eval_episodes,
        run.eval_log,
        on_boundary=boundary,
        on_eval=on_eval,
    )
    bar.close()
    tb.close()
    run.save(counters.env_steps, trainer.write_files, trainer.state_dict())
    trainer.fwd_model.save(run_dir / "forward_final.zip")
    shipped, step, rate = (
        run_dir / "forward_final.zip",
        counters.env_steps,
        counters.curve[-1]["success_rate"],
    )
    if best is not None and best.step is not None:
        shipped, step, rate = best.path, best.step, best.rate
    shutil.copyfile(shipped, run_dir / "forward.zip")
    trainer.rst_model.save(run_dir / "reset.zip")
    final = {k: v for k, v in asdict(counters).items() if k != "curve"} | {
        "mode": mode,
        "seed": seed,
        "success_rate": counters.curve[-1]["success_rate"],
        "q_min": trainer.q_min,
        "select": trainer.train_spec.select,
        "selected_step": step,
        "selected_success_rate": rate,
    }
    (run_dir / FINAL_FILE).write_text(json.dumps(final, indent=2) + "\n")
    run.close()
    return counters


def is_reset_free_run(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a reset-free run (its ``config.json`` names a mode)."""
    try:
        return "mode" in json.loads((run_dir / ResetFreeRunConfig.file_name).read_text())
    except (OSError, ValueError):
        return False


def _last_success(trainer: ResetFreeTrainer) -> str:
    curve = trainer.counters.curve
    return f"{curve[-1]['success_rate']:.0%}" if curve else "-"
