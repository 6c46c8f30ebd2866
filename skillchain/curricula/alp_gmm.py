"""ALP-GMM: a teacher that samples task parameters where absolute learning progress is high.

Follows Portelas et al. 2019 ("Teacher algorithms for curriculum learning of Deep RL in
continuously parameterized environments") as implemented in flowersteam/teachDeepRL
``teachers/algos/alp_gmm.py``:

- The ALP of an episode is ``|r - r_nn|``, where ``r_nn`` is the reward of the nearest
  (Euclidean) task among *all* previous tasks; it is 0 until ``alp_min_history`` (6) previous
  pairs exist.
- The first ``fit_rate`` tasks are drawn uniformly (bootstrap).
- Whenever ``len(tasks) % fit_rate == 0`` a Gaussian mixture is fitted to exactly the last
  ``fit_rate`` rows of ``[task, ALP]``: one ``GaussianMixture(k, covariance_type="full",
  n_init=1)`` per ``k`` in ``k_min..k_max``, keeping the lowest AIC.
- After the bootstrap a task is uniform with probability ``random_fraction``; otherwise a
  Gaussian is chosen with probability proportional to its mean on the ALP dimension (mixture
  weights are ignored; uniform if all are zero), sampled, its ALP coordinate dropped, and the
  result clipped to the bounds (no rejection).

Deviations from the reference, all deliberate:

- Task parameters are normalised to ``[0, 1]`` per dimension inside the teacher (the reference
  works in raw units), so that distances and covariances do not depend on the units chosen for
  each dimension. Callers see raw units only.
- Rewards must already be in ``[0, 1]`` (a success flag, or a return scaled with
  :func:`scale_return`); the teacher checks this instead of silently mixing scales.
- Randomness comes from one explicit ``numpy.random.Generator``; each refit draws the mixtures'
  ``random_state`` from it (the reference seeds the global RNG and reuses one seed), so a run is
  reproducible and resumable from :meth:`ALPGMMTeacher.state_dict`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture
from threadpoolctl import threadpool_limits

from skillchain.curricula._rng import rng_state, set_rng_state
from skillchain.errors import CheckpointError, CurriculumError

STATE_VERSION = 1
"""Version of the :meth:`ALPGMMTeacher.state_dict` layout."""

_SEED_BOUND = 2**31 - 1  # sklearn's random_state must fit in 32 bits
_BOUNDS_TOL = 1e-9  # relative slack for tasks on the bounds (float round-off)

FloatArray = NDArray[np.float64]


def scale_return(value: float, low: float, high: float) -> float:
    """An episode return mapped linearly from ``[low, high]`` to ``[0, 1]`` and clipped.

    Args:
        value: The return.
        low: The return that maps to 0.
        high: The return that maps to 1.

    Raises:
        CurriculumError: If ``low >= high`` or ``value`` is not finite.
    """
    if not low < high:
        raise CurriculumError(f"return scaling needs low < high (got {low}, {high})")
    if not math.isfinite(value):
        raise CurriculumError(f"episode return must be finite (got {value})")
    return min(1.0, max(0.0, (value - low) / (high - low)))


@dataclass(frozen=True)
class FittedGMM:
    """The selected Gaussian mixture over ``[normalised task, ALP]``.

    Attributes:
        means: ``(k, d + 1)`` component means; the last column is the ALP dimension.
        covariances: ``(k, d + 1, d + 1)`` full covariances.
        weights: ``(k,)`` mixture weights (kept for logs; sampling ignores them).
        candidate_ks: The numbers of components tried.
        aics: The AIC of each candidate, aligned with ``candidate_ks``.
        fitted_at: Number of updates when the fit happened.
    """

    means: FloatArray
    covariances: FloatArray
    weights: FloatArray
    candidate_ks: tuple[int, ...]
    aics: tuple[float, ...]
    fitted_at: int

    @property
    def n_components(self) -> int:
        """The number of components of the selected mixture."""
        return int(self.means.shape[0])

    @property
    def alp_means(self) -> FloatArray:
        """Each component's mean on the ALP dimension."""
        return self.means[:, -1]

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict (floats round-trip exactly through ``json``)."""
        return {
            "means": self.means.tolist(),
            "covariances": self.covariances.tolist(),
            "weights": self.weights.tolist(),
            "candidate_ks": list(self.candidate_ks),
            "aics": list(self.aics),
            "fitted_at": self.fitted_at,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FittedGMM:
        """The inverse of :meth:`to_json`."""
        return cls(
            means=np.asarray(data["means"], dtype=np.float64),
            covariances=np.asarray(data["covariances"], dtype=np.float64),
            weights=np.asarray(data["weights"], dtype=np.float64),
            candidate_ks=tuple(int(k) for k in data["candidate_ks"]),
            aics=tuple(float(a) for a in data["aics"]),
            fitted_at=int(data["fitted_at"]),
        )


@dataclass(frozen=True)
class TaskSample:
    """One sampled task and where it came from.

    Attributes:
        task: The task parameters in raw units (within the bounds).
        unit: The same task normalised to ``[0, 1]`` per dimension.
        component: Index of the Gaussian it was drawn from, or ``None`` for a uniform draw
            (bootstrap or random fraction).
    """

    task: FloatArray
    unit: FloatArray
    component: int | None


class _NearestNeighbours:
    """Exact Euclidean 1-NN over every point added so far.

    A KD-tree covers the first ``n_tree`` points and a brute-force scan the rest; the tree is
    rebuilt each time ``rebuild_every`` points have accumulated outside it (as the reference's
    buffered dataset does), so an update costs O(rebuild_every) instead of a full rebuild.
    ``n_tree`` depends on the number of points only, so a restored index answers exactly as the
    original did (including ties).
    """

    def __init__(self, rebuild_every: int) -> None:
        self._rebuild_every = rebuild_every
        self._points: list[FloatArray] = []
        self._tree: cKDTree | None = None
        self._n_tree = 0

    def __len__(self) -> int:
        return len(self._points)

    def reset(self, points: Sequence[FloatArray]) -> None:
        """Replaces the content by ``points`` (in their original order)."""
        self._points = [np.asarray(p, dtype=np.float64) for p in points]
        self._n_tree = (len(self._points) // self._rebuild_every) * self._rebuild_every
        self._tree = cKDTree(np.asarray(self._points[: self._n_tree])) if self._n_tree else None

    def add(self, point: FloatArray) -> None:
        """Adds one point."""
        self._points.append(point)
        if len(self._points) - self._n_tree >= self._rebuild_every:
            self._n_tree = len(self._points)
            self._tree = cKDTree(np.asarray(self._points))

    def nearest(self, query: FloatArray) -> int:
        """Index of the point nearest to ``query`` (the earliest one on a tie across the parts).

        Raises:
            CurriculumError: If there are no points.
        """
        if not self._points:
            raise CurriculumError("nearest neighbour asked of an empty task history")
        best_index, best_dist = -1, math.inf
        if self._tree is not None:
            dist, index = self._tree.query(query, k=1)
            best_index, best_dist = int(index), float(dist)
        if len(self._points) > self._n_tree:
            tail = np.asarray(self._points[self._n_tree :])
            dists = np.linalg.norm(tail - query, axis=1)
            j = int(np.argmin(dists))
            if float(dists[j]) < best_dist:
                best_index = self._n_tree + j
        return best_index


class ALPGMMTeacher:
    """Samples task-parameter vectors where the student's absolute learning progress is high.

    Use: ``task = teacher.sample_task()``, run an episode with it, then
    ``teacher.update(task, reward)`` with ``reward`` in ``[0, 1]``. The first ``fit_rate``
    updates keep sampling uniform; the mixture is refitted at every multiple of ``fit_rate``
    updates (so several samples drawn before their updates are all drawn from the same fit).

    Args:
        low: Lower bound of each task dimension (raw units).
        high: Upper bound of each task dimension; ``high > low`` everywhere.
        rng: The generator this teacher owns (or a seed for one). Its state is part of
            :meth:`state_dict`.
        fit_rate: Updates between two mixture fits; also the bootstrap length and the number
            of most recent ``[task, ALP]`` rows fitted.
        random_fraction: Probability of a uniform task after the bootstrap.
        k_min: Fewest mixture components tried.
        k_max: Most mixture components tried (``<= fit_rate``: a mixture needs at least as many
            rows as components).
        alp_min_history: Previous ``(task, reward)`` pairs needed before ALP is computed (the
            reference's 6); before that an episode's ALP is 0.
        nn_rebuild_every: Points accumulated outside the KD-tree before it is rebuilt (a speed
            knob that does not change any result).

    Raises:
        CurriculumError: On inconsistent bounds or settings.
    """

    def __init__(
        self,
        low: ArrayLike,
        high: ArrayLike,
        rng: np.random.Generator | int,
        *,
        fit_rate: int = 250,
        random_fraction: float = 0.2,
        k_min: int = 2,
        k_max: int = 10,
        alp_min_history: int = 6,
        nn_rebuild_every: int = 500,
    ) -> None:
        self.low = np.atleast_1d(np.asarray(low, dtype=np.float64)).copy()
        self.high = np.atleast_1d(np.asarray(high, dtype=np.float64)).copy()
        if self.low.ndim != 1 or self.low.shape != self.high.shape or self.low.size == 0:
            raise CurriculumError(
                f"low and high must be vectors of one length (got shapes {self.low.shape}, {self.high.shape})"
            )
        if not (np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high))):
            raise CurriculumError("task bounds must be finite")
        if np.any(self.low >= self.high):
            raise CurriculumError(f"every task dimension needs low < high (got {self.low}, {self.high})")
        if fit_rate < 1:
            raise CurriculumError(f"fit_rate must be >= 1 (got {fit_rate})")
        if not 0.0 <= random_fraction <= 1.0:
            raise CurriculumError(f"random_fraction must be in [0, 1] (got {random_fraction})")
        if not 1 <= k_min <= k_max:
            raise CurriculumError(f"need 1 <= k_min <= k_max (got {k_min}, {k_max})")
        if k_max > fit_rate:
            raise CurriculumError(f"k_max ({k_max}) cannot exceed fit_rate ({fit_rate}), the rows fitted")
        if alp_min_history < 1:
            raise CurriculumError(f"alp_min_history must be >= 1 (got {alp_min_history})")
        if nn_rebuild_every < 1:
            raise CurriculumError(f"nn_rebuild_every must be >= 1 (got {nn_rebuild_every})")
        self.fit_rate = fit_rate
        self.random_fraction = random_fraction
        self.k_min = k_min
        self.k_max = k_max
        self.alp_min_history = alp_min_history
        self.nn_rebuild_every = nn_rebuild_every
        self._span = self.high - self.low
        self._rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._tasks: list[FloatArray] = []  # normalised
        self._rewards: list[float] = []
        self._alps: list[float] = []
        self._nn = _NearestNeighbours(nn_rebuild_every)
        self._gmm: FittedGMM | None = None

    # -- read-only views ---------------------------------------------------------------------

    @property
    def dim(self) -> int:
        """Number of task dimensions."""
        return int(self.low.size)

    @property
    def n_updates(self) -> int:
        """Number of ``(task, reward)`` pairs received."""
        return len(self._tasks)

    @property
    def bootstrapping(self) -> bool:
        """Whether tasks are still drawn uniformly because fewer than ``fit_rate`` updates came."""
        return self.n_updates < self.fit_rate

    @property
    def gmm(self) -> FittedGMM | None:
        """The current mixture (``None`` before the first fit)."""
        return self._gmm

    @property
    def tasks(self) -> FloatArray:
        """All tasks received, in raw units, ``(n_updates, dim)``."""
        return self.to_raw(np.asarray(self._tasks).reshape(-1, self.dim))

    @property
    def rewards(self) -> FloatArray:
        """All rewards received."""
        return np.asarray(self._rewards, dtype=np.float64)

    @property
    def alps(self) -> FloatArray:
        """The ALP computed for each update."""
        return np.asarray(self._alps, dtype=np.float64)

    # -- units -------------------------------------------------------------------------------

    def to_unit(self, task: ArrayLike) -> FloatArray:
        """Raw task parameters → ``[0, 1]`` per dimension (no checks, no clipping)."""
        return (np.asarray(task, dtype=np.float64) - self.low) / self._span

    def to_raw(self, unit: ArrayLike) -> FloatArray:
        """``[0, 1]`` coordinates → raw task parameters, clipped to the bounds."""
        raw = self.low + np.asarray(unit, dtype=np.float64) * self._span
        return np.clip(raw, self.low, self.high)  # low + 1.0 * span may round past high

    # -- teaching ----------------------------------------------------------------------------

    def sample(self) -> TaskSample:
        """Draws the next task, with where it came from."""
        if self.bootstrapping or self._rng.random() < self.random_fraction:
            unit = self._rng.uniform(0.0, 1.0, size=self.dim)
            return TaskSample(task=self.to_raw(unit), unit=unit, component=None)
        gmm = self._gmm
        assert gmm is not None, "a mixture is fitted at the end of the bootstrap"
        # Means on the ALP dimension are averages of ALPs >= 0; clip guards round-off only.
        alp = np.clip(gmm.alp_means, 0.0, None)
        total = float(alp.sum())
        k = gmm.n_components
        component = int(self._rng.integers(k)) if total <= 0.0 else int(self._rng.choice(k, p=alp / total))
        drawn = self._rng.multivariate_normal(gmm.means[component], gmm.covariances[component])
        unit = np.clip(drawn[:-1], 0.0, 1.0)  # drop the ALP dimension; clip, no rejection
        return TaskSample(task=self.to_raw(unit), unit=unit, component=component)

    def sample_task(self) -> FloatArray:
        """Draws the next task's parameters (raw units, within the bounds)."""
        return self.sample().task

    def update(self, task: ArrayLike, reward: float) -> float:
        """Records an episode's outcome; refits the mixture at every ``fit_rate``-th update.

        Args:
            task: The task parameters the episode ran with (raw units, within the bounds).
            reward: The episode's outcome in ``[0, 1]`` (success, or :func:`scale_return`).

        Returns:
            The episode's absolute learning progress.

        Raises:
            CurriculumError: If ``task`` has the wrong shape or lies outside the bounds, or
                ``reward`` is not in ``[0, 1]``.
        """
        unit = self._check_task(task)
        r = float(reward)
        if not 0.0 <= r <= 1.0:  # also rejects NaN
            raise CurriculumError(
                f"teacher rewards must be in [0, 1] (got {reward}); pass success, or a return "
                "scaled with scale_return"
            )
        alp = 0.0
        if len(self._tasks) >= self.alp_min_history:
            alp = abs(r - self._rewards[self._nn.nearest(unit)])
        self._tasks.append(unit)
        self._rewards.append(r)
        self._alps.append(alp)
        self._nn.add(unit)
        if len(self._tasks) % self.fit_rate == 0:
            self._fit()
        return alp

    def _check_task(self, task: ArrayLike) -> FloatArray:
        raw = np.asarray(task, dtype=np.float64).reshape(-1)
        if raw.shape != (self.dim,) or not np.all(np.isfinite(raw)):
            raise CurriculumError(f"a task must be {self.dim} finite numbers (got {task!r})")
        unit = self.to_unit(raw)
        if np.any(unit < -_BOUNDS_TOL) or np.any(unit > 1.0 + _BOUNDS_TOL):
            raise CurriculumError(f"task {raw.tolist()} lies outside the bounds {self.low} .. {self.high}")
        return np.clip(unit, 0.0, 1.0)

    def _fit(self) -> None:
        """Fits the candidate mixtures to the last ``fit_rate`` rows and keeps the lowest AIC."""
        rows = slice(-self.fit_rate, None)
        data = np.column_stack([np.asarray(self._tasks[rows]), np.asarray(self._alps[rows])])
        seed = int(self._rng.integers(_SEED_BOUND))  # one seed per refit, as the reference shares one
        ks = tuple(range(self.k_min, self.k_max + 1))
        best: GaussianMixture | None = None
        aics: list[float] = []
        # The matrices are (d + 1)-square: BLAS threads only add overhead (5x here on 2 cores).
        with warnings.catch_warnings(), threadpool_limits(limits=1):
            # A candidate whose EM did not converge (or found fewer distinct clusters than k on
            # repeated tasks) is still a valid candidate; AIC decides, as in the reference.
            warnings.simplefilter("ignore", ConvergenceWarning)
            for k in ks:
                gm = GaussianMixture(n_components=k, covariance_type="full", n_init=1, random_state=seed)
                gm.fit(data)
                aics.append(float(gm.aic(data)))
                if best is None or aics[-1] < min(aics[:-1], default=math.inf):
                    best = gm
        assert best is not None
        self._gmm = FittedGMM(
            means=np.array(best.means_, dtype=np.float64),
            covariances=np.array(best.covariances_, dtype=np.float64),
            weights=np.array(best.weights_, dtype=np.float64),
            candidate_ks=ks,
            aics=tuple(aics),
            fitted_at=len(self._tasks),
        )

    # -- persistence -------------------------------------------------------------------------

    def config(self) -> dict[str, Any]:
        """The settings a saved state must match to be loaded."""
        return {
            "low": self.low.tolist(),
            "high": self.high.tolist(),
            "fit_rate": self.fit_rate,
            "random_fraction": self.random_fraction,
            "k_min": self.k_min,
            "k_max": self.k_max,
            "alp_min_history": self.alp_min_history,
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly where this teacher stands, as plain JSON data."""
        return {
            "version": STATE_VERSION,
            "config": self.config(),
            "tasks": [t.tolist() for t in self._tasks],
            "rewards": list(self._rewards),
            "alps": list(self._alps),
            "rng": rng_state(self._rng),
            "gmm": None if self._gmm is None else self._gmm.to_json(),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restores a :meth:`state_dict`; sampling then continues exactly as the saved teacher's.

        Raises:
            CheckpointError: If the state is malformed or was saved with other settings.
        """
        try:
            version = state["version"]
            if version != STATE_VERSION:
                raise CheckpointError(f"ALP-GMM state version {version}, expected {STATE_VERSION}")
            saved = dict(state["config"])
            for key, value in self.config().items():
                if saved.get(key) != value:
                    raise CheckpointError(
                        f"ALP-GMM state was saved with {key}={saved.get(key)!r}, this teacher has {value!r}"
                    )
            tasks = [np.asarray(t, dtype=np.float64) for t in state["tasks"]]
            rewards = [float(r) for r in state["rewards"]]
            alps = [float(a) for a in state["alps"]]
            if not len(tasks) == len(rewards) == len(alps):
                raise CheckpointError("ALP-GMM state has tasks, rewards and alps of different lengths")
            if any(t.shape != (self.dim,) for t in tasks):
                raise CheckpointError(f"ALP-GMM state has tasks that are not {self.dim}-vectors")
            gmm = None if state["gmm"] is None else FittedGMM.from_json(state["gmm"])
            if gmm is None and len(tasks) >= self.fit_rate:
                raise CheckpointError("ALP-GMM state is past its bootstrap but has no fitted mixture")
            rng = np.random.Generator(type(self._rng.bit_generator)())
            set_rng_state(rng, state["rng"])  # on a scratch copy: a bad state changes nothing
        except CheckpointError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"malformed ALP-GMM state: {exc!r}") from None
        self._tasks, self._rewards, self._alps, self._gmm = tasks, rewards, alps, gmm
        self._nn.reset(tasks)
        self._rng.bit_generator.state = rng.bit_generator.state
