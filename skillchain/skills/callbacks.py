"""SB3 callbacks of skill training: periodic evaluation, atomic checkpoints, a progress bar."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes, sb3_policy


class WallClock:
    """Wall time of a run across resumes."""

    def __init__(self, before: float = 0.0) -> None:
        self.before = before
        self.started = time.monotonic()

    def total(self) -> float:
        """Seconds spent in this run so far, including earlier processes."""
        return self.before + time.monotonic() - self.started


class PeriodicEval(BaseCallback):
    """Evaluates the deterministic policy every ``every`` steps on fixed validation seeds.

    Appends ``{"step", "success_rate", …}`` lines to ``eval.jsonl`` and logs ``eval/*``.
    """

    def __init__(
        self,
        env: SkillEnv,
        seeds: list[int],
        every: int,
        log_file: Path,
        clock: WallClock,
        on_result: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        super().__init__()
        self.env, self.seeds, self.every = env, seeds, every
        self.log_file, self.clock = log_file, clock
        self.on_result = on_result
        self.last_step = -1
        self.last_rate: float | None = None

    def evaluate(self) -> dict[str, Any]:
        """Runs the evaluation now and records it."""
        res = run_episodes(self.env, sb3_policy(self.model), self.seeds, name="train", seed=0)
        row = {
            "step": int(self.model.num_timesteps),
            "success_rate": res.success_rate,
            "successes": res.successes,
            "episodes": res.episodes,
            "mean_length": res.mean_length,
            "mean_return": res.mean_return,
            "wall_time_s": round(self.clock.total(), 2),
        }
        with open(self.log_file, "a") as f:
            f.write(json.dumps(row) + "\n")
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
        if self.model.num_timesteps == 0:
            self.evaluate()  # the learning curve's first point

    def _on_step(self) -> bool:
        if self.model.num_timesteps % self.every == 0 and self.model.num_timesteps != self.last_step:
            self.evaluate()
        return True


class AtomicCheckpoint(BaseCallback):
    """Calls ``save(step)`` every ``every`` steps (the save itself is atomic)."""

    def __init__(self, every: int, save: Callable[[int], None]) -> None:
        super().__init__()
        self.every, self.save = every, save

    def _on_step(self) -> bool:
        if self.model.num_timesteps % self.every == 0:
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
        self.bar.update(1)
        if self.evaluator.last_rate is not None:
            self.bar.set_postfix(success=f"{self.evaluator.last_rate:.0%}", refresh=False)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()
