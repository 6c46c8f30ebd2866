"""Start-state banks: physics snapshots of the terminal states of preceding skills.

A bank lets a skill start where its predecessor really ends (T-STAR style) at the cost of a
restore instead of a replay. Banks are ``.npz`` files: the stacked MuJoCo states, robosuite's
step counters, and the controllers' array attributes as JSON.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.errors import CheckpointError
from skillchain.parallel import SERIAL, Parallel, map_seeds
from skillchain.seeding import Stream, seeds
from skillchain.sim.snapshot import Snapshot


@dataclass(frozen=True)
class StartBank:
    """A set of start states for one scene.

    Attributes:
        snapshots: The states.
        scene_hash: Hash of the scene spec they were taken in (restoring into another scene
            would be meaningless).
        source: How they were made (skills, policies), for the record.
    """

    snapshots: tuple[Snapshot, ...]
    scene_hash: str
    source: str

    def sample(self, rng: np.random.Generator) -> Snapshot:
        """A uniformly drawn snapshot."""
        return self.snapshots[int(rng.integers(len(self.snapshots)))]

    def save(self, path: Path) -> None:
        """Writes the bank as ``.npz`` (atomically)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        controllers = [[{k: v.tolist() for k, v in c.items()} for c in s.controllers] for s in self.snapshots]
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(
            tmp,
            physics=np.stack([s.physics for s in self.snapshots]),
            env_timestep=np.array([s.env_timestep for s in self.snapshots]),
            controllers=np.array(json.dumps(controllers)),
            objects=np.array(json.dumps([list(s.objects) for s in self.snapshots])),
            grippers=np.array(json.dumps([[g.tolist() for g in s.grippers] for s in self.snapshots])),
            flows=np.array(json.dumps([[list(f) for f in s.flows] for s in self.snapshots])),
            meta=np.array(json.dumps({"scene_hash": self.scene_hash, "source": self.source})),
        )
        tmp.replace(path)

    @classmethod
    def load(cls, path: Path, scene_hash: str | None = None) -> StartBank:
        """Reads a bank, optionally checking that it belongs to the scene ``scene_hash``.

        Raises:
            CheckpointError: Missing, unreadable, or made for another scene.
        """
        try:
            with np.load(path) as f:
                physics, steps = f["physics"], f["env_timestep"]
                controllers = json.loads(str(f["controllers"]))
                objects = json.loads(str(f["objects"]))
                meta = json.loads(str(f["meta"]))
                grippers = json.loads(str(f["grippers"])) if "grippers" in f else None
                flows = json.loads(str(f["flows"])) if "flows" in f else [[] for _ in steps]
        except FileNotFoundError:
            raise CheckpointError(f"no start bank at {path}; make one with: skillchain bank SKILL") from None
        except (OSError, ValueError, KeyError) as exc:
            raise CheckpointError(f"{path}: not a start bank ({exc})") from None
        if scene_hash is not None and meta["scene_hash"] != scene_hash:
            raise CheckpointError(
                f"{path} was made in another scene (hash {meta['scene_hash']}, current {scene_hash}); "
                "make it again with: skillchain bank SKILL"
            )
        if grippers is None:
            raise CheckpointError(
                f"{path} was made before banks stored the grippers' state (its hands would open on "
                "restore); make it again with: skillchain bank SKILL"
            )
        snaps = tuple(
            Snapshot(
                physics=p,
                controllers=tuple({k: np.asarray(v) for k, v in c.items()} for c in ctrl),
                env_timestep=int(n),
                objects=tuple(objs),
                grippers=tuple(np.asarray(g) for g in grip),
                flows=tuple((int(r), float(c)) for r, c in flow),
            )
            for p, n, ctrl, objs, grip, flow in zip(
                physics, steps, controllers, objects, grippers, flows, strict=True
            )
        )
        return cls(snaps, meta["scene_hash"], meta["source"])


class BankWorker:
    """Collects start states by seed: one per parallel worker, its env and policies built once.

    Args:
        spec: The skill spec whose preceding chain runs (its start without a bank).
        policy: ``library`` (the shipped predecessors) or ``oracle``.
    """

    def __init__(self, spec: Any, policy: str) -> None:
        # Imported here: the skill env itself reads banks.
        from skillchain.skills.env import SkillEnv
        from skillchain.skills.evaluate import chain_start_env

        self.env = chain_start_env(spec) if policy == "library" else SkillEnv(spec)

    def run(self, seed: int) -> tuple[Snapshot, int]:
        """The start state of the episode ``seed``, and the predecessor runs that failed first."""
        before = self.env.chain_failures
        self.env.reset(seed=seed)
        return self.env.scene.snapshot(), self.env.chain_failures - before

    def close(self) -> None:
        self.env.close()


def collect(
    spec: Any, policy: str, episodes: int, seed: int, progress: bool = True, parallel: Parallel = SERIAL
) -> tuple[list[Snapshot], int]:
    """Start states of ``spec``'s skill: the terminal states of its preceding chain, run by the
    ``policy`` (``library`` or ``oracle``) predecessors, as snapshots, one per seed of the bank
    stream.

    Returns:
        The snapshots and how many predecessor runs failed on the way.
    """
    mapped = map_seeds(
        functools.partial(BankWorker, spec, policy),
        seeds(Stream.BANK, seed, episodes),
        parallel,
        desc="bank",
        progress=progress,
    )
    return [snap for snap, _ in mapped.results], sum(failed for _, failed in mapped.results)
