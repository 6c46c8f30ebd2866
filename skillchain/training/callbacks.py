"""Small SB3 callbacks the trainers compose: periodic evaluation, checkpoints, a progress bar,
the teacher's log."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from skillchain.curricula.skill_teacher import TeacherCurriculum
from skillchain.skills.actors import policy_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes
from skillchain.training.run import Run


class PeriodicEval(BaseCallback):
    """Evaluates the deterministic policy every ``every`` steps on fixed validation seeds
    (when the step count crosses a multiple of ``every``: with K envs it moves K at a time).

    Appends ``{"step", "success_rate", …}`` lines to ``eval.jsonl`` and logs ``eval/*``.
    """

    def __init__(
        self,
        env: SkillEnv,
        seeds: list[int],
        every: int,
        run: Run,
        on_result: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        super().__init__()
        self.env, self.seeds, self.every = env, seeds, every
        self.run = run
        self.on_result = on_result
        self.last_step = -1
        self.last_rate: float | None = None
        self.due = 0

    def evaluate(self) -> dict[str, Any]:
        """Runs the evaluation now and records it."""
        res = run_episodes(self.env, policy_actor(self.model), self.seeds, name="train", seed=0)
        row = {
            "step": int(self.model.num_timesteps),
            "success_rate": res.success_rate,
            "successes": res.successes,
            "episodes": res.episodes,
            "mean_length": res.mean_length,
            "mean_return": res.mean_return,
            "wall_time_s": round(self.run.clock.total(), 2),
        }
        self.run.log_eval(row)
        self.logger.record("eval/success_rate", res.success_rate)
        self.logger.record("eval/mean_length", res.mean_length)
        self.logger.record("eval/mean_return", res.mean_return)
        self.logger.dump(self.model.num_timesteps)
        self.last_step = int(self.model.num_timesteps)
        self.last_rate = res.success_rate
        if self.on_result is not None:
            self.on_result(row)
        return row

    def _on_training_start(self) -> None:
        self.due = self.model.num_timesteps // self.every
        if self.model.num_timesteps == 0:
            self.evaluate()  # the learning curve's first point

    def _on_step(self) -> bool:
        if self.model.num_timesteps // self.every > self.due:
            self.due = self.model.num_timesteps // self.every
            self.evaluate()
        return True


class AtomicCheckpoint(BaseCallback):
    """Calls ``save(step)`` whenever the step count crosses a multiple of ``every`` (the save
    itself is atomic)."""

    def __init__(self, every: int, save: Callable[[int], None]) -> None:
        super().__init__()
        self.every, self.save = every, save
        self.due = 0

    def _on_training_start(self) -> None:
        self.due = self.model.num_timesteps // self.every

    def _on_step(self) -> bool:
        if self.model.num_timesteps // self.every > self.due:
            self.due = self.model.num_timesteps // self.every
            self.save(int(self.model.num_timesteps))
        return True


class Progress(BaseCallback):
    """A tqdm bar over the run's total steps (ETA included), starting where a resume starts."""

    def __init__(self, total: int, start: int, evaluator: PeriodicEval, enabled: bool) -> None:
        super().__init__()
        self.bar = tqdm(
            total=total,
            initial=start,
            unit="step",
            desc="train",
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=1.0,
        )
        self.evaluator = evaluator

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)  # a step of every env
        if self.evaluator.last_rate is not None:
            self.bar.set_postfix(success=f"{self.evaluator.last_rate:.0%}", refresh=False)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class TeacherLog(BaseCallback):
    """Logs the teacher under ``curriculum/*`` and appends a row to ``curriculum.jsonl`` at
    every mixture refit (what the teacher believes, as the run goes)."""

    def __init__(self, teacher: TeacherCurriculum, run: Run, log: str) -> None:
        super().__init__()
        self.teacher, self.run, self.log = teacher, run, log
        self.fits = teacher.teacher.n_updates // teacher.spec.fit_rate

    def _on_step(self) -> bool:
        fits = self.teacher.teacher.n_updates // self.teacher.spec.fit_rate
        if fits != self.fits:
            self.fits = fits
            stats = self.teacher.stats()
            for k, v in stats.items():
                self.logger.record(f"curriculum/{k}", v)
            gmm = self.teacher.teacher.gmm
            row: dict[str, Any] = {"step": int(self.model.num_timesteps), **stats}
            if gmm is not None:
                row["alp_means"] = gmm.alp_means.tolist()
                row["means"] = [self.teacher.teacher.to_raw(m[:-1]).tolist() for m in gmm.means]
            self.run.append(self.log, row)
        return True
