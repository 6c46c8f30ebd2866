"""ALP-GMM teacher: each behaviour of the reference (REFERENCE.md "ALP-GMM") on synthetic data."""

from __future__ import annotations

import json
from typing import Any, ClassVar

import numpy as np
import pytest
from scipy import stats
from sklearn.mixture import GaussianMixture

import skillchain.curricula.alp_gmm as alp_gmm
from skillchain.curricula import ALPGMMTeacher, scale_return
from skillchain.errors import CheckpointError, CurriculumError


def _feed(teacher: ALPGMMTeacher, n: int, reward_of: Any = None) -> list[float]:
    """Samples and updates ``n`` times; rewards default to a smooth function of the task."""
    alps = []
    for _ in range(n):
        task = teacher.sample_task()
        unit = teacher.to_unit(task)
        reward = float(np.clip(unit.mean(), 0, 1)) if reward_of is None else reward_of(task)
        alps.append(teacher.update(task, reward))
    return alps


class _FakeGMM:
    """Stands in for sklearn's GaussianMixture with planned components and AICs per k."""

    means: ClassVar[dict[int, np.ndarray]] = {}
    covariances: ClassVar[dict[int, np.ndarray]] = {}
    weights: ClassVar[dict[int, np.ndarray]] = {}
    aic_by_k: ClassVar[dict[int, float]] = {}
    created: ClassVar[list[dict[str, Any]]] = []

    def __init__(self, n_components: int, covariance_type: str, n_init: int, random_state: int) -> None:
        self.k = n_components
        self.created.append(
            {"k": n_components, "covariance_type": covariance_type, "n_init": n_init, "seed": random_state}
        )

    def fit(self, data: np.ndarray) -> _FakeGMM:
        dim = data.shape[1]
        self.means_ = self.means.get(self.k, np.zeros((self.k, dim)))
        self.covariances_ = self.covariances.get(self.k, np.stack([np.eye(dim) * 1e-6] * self.k))
        self.weights_ = self.weights.get(self.k, np.full(self.k, 1.0 / self.k))
        return self

    def aic(self, data: np.ndarray) -> float:
        return self.aic_by_k.get(self.k, 0.0)


def _fake(
    monkeypatch: pytest.MonkeyPatch,
    means: dict[int, list[list[float]]] | None = None,
    covariances: dict[int, np.ndarray] | None = None,
    weights: dict[int, list[float]] | None = None,
    aic_by_k: dict[int, float] | None = None,
) -> type[_FakeGMM]:
    cls = type(
        "Fake",
        (_FakeGMM,),
        {
            "means": {k: np.asarray(v, dtype=float) for k, v in (means or {}).items()},
            "covariances": covariances or {},
            "weights": {k: np.asarray(v, dtype=float) for k, v in (weights or {}).items()},
            "aic_by_k": aic_by_k or {},
            "created": [],
        },
    )
    monkeypatch.setattr(alp_gmm, "GaussianMixture", cls)
    return cls


def _past_bootstrap(teacher: ALPGMMTeacher) -> None:
    _feed(teacher, teacher.fit_rate)
    assert not teacher.bootstrapping and teacher.gmm is not None


# -- bootstrap -------------------------------------------------------------------------------


def test_first_fit_rate_tasks_are_uniform_then_gmm() -> None:
    teacher = ALPGMMTeacher([-1.0, 10.0], [1.0, 20.0], rng=0, fit_rate=200, random_fraction=0.0)
    sources, units = [], []
    for _ in range(260):
        s = teacher.sample()
        sources.append(s.component)
        units.append(s.unit)
        assert np.all(s.task >= teacher.low) and np.all(s.task <= teacher.high)
        teacher.update(s.task, float(s.unit[0] < 0.5))
    assert sources[:200] == [None] * 200  # exactly fit_rate uniform draws
    assert all(c is not None for c in sources[200:])  # random_fraction = 0: only the mixture after
    boot = np.asarray(units[:200])
    for d in range(2):  # uniform over each (normalised) dimension
        assert stats.kstest(boot[:, d], "uniform").pvalue > 0.01


def test_no_gmm_before_the_first_fit() -> None:
    teacher = ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=30)
    _feed(teacher, 29)
    assert teacher.gmm is None and teacher.bootstrapping
    _feed(teacher, 1)
    assert teacher.gmm is not None and teacher.gmm.fitted_at == 30


# -- ALP -------------------------------------------------------------------------------------


def test_alp_is_zero_until_six_previous_pairs() -> None:
    teacher = ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=100)
    rewards = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.3]
    tasks = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 0.21]
    alps = [teacher.update([t], r) for t, r in zip(tasks, rewards, strict=True)]
    assert alps[:6] == [0.0] * 6  # despite rewards that differ from their neighbours'
    assert alps[6] == pytest.approx(abs(0.3 - 1.0))  # the 7th: nearest previous task is 0.2


def test_alp_min_history_is_configurable() -> None:
    teacher = ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=100, alp_min_history=2)
    assert teacher.update([0.1], 1.0) == 0.0
    assert teacher.update([0.9], 0.0) == 0.0
    assert teacher.update([0.85], 0.4) == pytest.approx(0.4)


def test_alp_uses_the_nearest_of_all_previous_tasks_even_the_oldest() -> None:
    teacher = ALPGMMTeacher([0.0, 0.0], [1.0, 1.0], rng=0, fit_rate=2000)
    teacher.update([0.05, 0.05], 0.9)  # the oldest task, alone in its corner
    rng = np.random.default_rng(1)
    for _ in range(1200):  # far more than the KD-tree buffer, all far from the corner
        teacher.update(rng.uniform(0.5, 1.0, size=2), 0.1)
    assert teacher.update([0.06, 0.04], 0.2) == pytest.approx(abs(0.2 - 0.9))


@pytest.mark.parametrize("rebuild_every", [1, 7, 500])
def test_alp_matches_brute_force_nearest_neighbour(rebuild_every: int) -> None:
    # Bounds of very different scales: the neighbour is the Euclidean nearest in [0, 1]^d.
    low, high = np.array([0.0, -50.0, 1e-3]), np.array([1.0, 50.0, 2e-3])
    teacher = ALPGMMTeacher(low, high, rng=0, fit_rate=1000, nn_rebuild_every=rebuild_every)
    rng = np.random.default_rng(2)
    tasks: list[np.ndarray] = []
    rewards: list[float] = []
    for _ in range(300):
        task = rng.uniform(low, high)
        reward = float(rng.random())
        alp = teacher.update(task, reward)
        if len(tasks) >= 6:
            unit = (np.asarray(tasks) - low) / (high - low)
            nearest = int(np.argmin(np.linalg.norm(unit - (task - low) / (high - low), axis=1)))
            assert alp == pytest.approx(abs(reward - rewards[nearest]))
        else:
            assert alp == 0.0
        tasks.append(task)
        rewards.append(reward)
    np.testing.assert_allclose(teacher.tasks, np.asarray(tasks))
    np.testing.assert_allclose(teacher.rewards, rewards)


# -- fitting ---------------------------------------------------------------------------------


def test_refit_only_at_multiples_of_fit_rate_on_the_last_rows(monkeypatch: pytest.MonkeyPatch) -> None:
    fits: list[tuple[int, int, np.ndarray, dict[str, Any]]] = []
    updates = [0]

    class Spy(GaussianMixture):
        def fit(self, X: np.ndarray, y: Any = None) -> Spy:
            params = self.get_params()
            fits.append((updates[0], self.n_components, np.array(X), params))
            return super().fit(X)

    monkeypatch.setattr(alp_gmm, "GaussianMixture", Spy)
    teacher = ALPGMMTeacher([0.0, 0.0], [2.0, 4.0], rng=3, fit_rate=20, k_min=2, k_max=4)
    expected_rows: dict[int, np.ndarray] = {}
    for n in range(1, 66):
        updates[0] = n
        task = teacher.sample_task()
        teacher.update(task, float(task[0] > 1.0))
        unit = teacher.to_unit(teacher.tasks)
        expected_rows[n] = np.column_stack([unit[-20:], teacher.alps[-20:]])
    assert sorted({at for at, *_ in fits}) == [20, 40, 60]
    for at in (20, 40, 60):
        batch = [f for f in fits if f[0] == at]
        assert [k for _, k, _, _ in batch] == [2, 3, 4]
        for _, _, data, params in batch:
            assert data.shape == (20, 3)
            np.testing.assert_array_equal(data, expected_rows[at])
            assert params["covariance_type"] == "full" and params["n_init"] == 1
        assert len({p["random_state"] for *_, p in batch}) == 1  # one seed per refit
    assert teacher.gmm is not None and teacher.gmm.fitted_at == 60


def test_lowest_aic_wins(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = _fake(monkeypatch, aic_by_k={2: 5.0, 3: 1.0, 4: -3.0, 5: 2.0, 6: -1.0})
    teacher = ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=10, k_min=2, k_max=6)
    _past_bootstrap(teacher)
    gmm = teacher.gmm
    assert gmm is not None
    assert [c["k"] for c in fake.created] == [2, 3, 4, 5, 6]
    assert gmm.n_components == 4
    assert gmm.candidate_ks == (2, 3, 4, 5, 6) and gmm.aics == (5.0, 1.0, -3.0, 2.0, -1.0)


def test_real_fit_selects_argmin_aic_and_recovers_clusters() -> None:
    teacher = ALPGMMTeacher([0.0, 0.0], [1.0, 1.0], rng=0, fit_rate=300, alp_min_history=10_000)
    rng = np.random.default_rng(4)
    centres = np.array([[0.15, 0.15], [0.85, 0.2], [0.5, 0.85]])
    for i in range(300):  # three tight blobs (ALP is 0 throughout: min history not reached)
        teacher.update(np.clip(centres[i % 3] + rng.normal(0, 0.02, 2), 0, 1), 0.0)
    gmm = teacher.gmm
    assert gmm is not None
    assert gmm.n_components == gmm.candidate_ks[int(np.argmin(gmm.aics))]
    assert gmm.n_components >= 3
    for c in centres:  # each blob has a component at its centre
        assert np.min(np.linalg.norm(gmm.means[:, :2] - c, axis=1)) < 0.03


# -- sampling --------------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [0.2, 0.5])
def test_random_fraction_of_uniform_tasks(monkeypatch: pytest.MonkeyPatch, fraction: float) -> None:
    _fake(monkeypatch, means={2: [[0.5, 0.5], [0.5, 0.5]]})
    teacher = ALPGMMTeacher([0.0], [1.0], rng=5, fit_rate=10, k_max=2, random_fraction=fraction)
    _past_bootstrap(teacher)
    n = 5000
    uniform = sum(teacher.sample().component is None for _ in range(n))
    sd = np.sqrt(fraction * (1 - fraction) / n)
    assert abs(uniform / n - fraction) < 4 * sd


def test_default_random_fraction_is_point_two() -> None:
    assert ALPGMMTeacher([0.0], [1.0], rng=0).random_fraction == 0.2


def test_gaussian_chosen_in_proportion_to_alp_mean_not_weight(monkeypatch: pytest.MonkeyPatch) -> None:
    means = [[0.1, 0.6], [0.5, 0.3], [0.9, 0.1]]  # [task, mean ALP]
    # Mixture weights that disagree with the ALP means: sampling must ignore them.
    _fake(monkeypatch, means={3: means}, weights={3: [0.01, 0.01, 0.98]})
    teacher = ALPGMMTeacher([0.0], [10.0], rng=6, fit_rate=10, k_min=3, k_max=3, random_fraction=0.0)
    _past_bootstrap(teacher)
    assert teacher.gmm is not None
    np.testing.assert_array_equal(teacher.gmm.weights, [0.01, 0.01, 0.98])
    n = 6000
    samples = [teacher.sample() for _ in range(n)]
    counts = np.bincount([s.component for s in samples if s.component is not None], minlength=3)
    np.testing.assert_allclose(counts / n, [0.6, 0.3, 0.1], atol=0.025)
    for s in samples[:50]:  # each task comes from its component (tiny covariance), ALP dropped
        assert s.task.shape == (1,)
        assert s.task[0] == pytest.approx(10 * means[s.component or 0][0], abs=0.05)


def test_gaussian_chosen_uniformly_when_all_alp_means_are_zero(monkeypatch: pytest.MonkeyPatch) -> None:
    _fake(monkeypatch, means={4: [[0.1, 0.0], [0.3, 0.0], [0.6, 0.0], [0.9, 0.0]]})
    teacher = ALPGMMTeacher([0.0], [1.0], rng=7, fit_rate=10, k_min=4, k_max=4, random_fraction=0.0)
    _past_bootstrap(teacher)
    n = 4000
    counts = np.bincount([teacher.sample().component or 0 for _ in range(n)], minlength=4)
    np.testing.assert_allclose(counts / n, [0.25] * 4, atol=0.03)


def test_samples_are_clipped_to_the_bounds_without_rejection(monkeypatch: pytest.MonkeyPatch) -> None:
    cov = np.diag([0.01, 0.01, 1e-6])
    # One component far above the upper bound on dim 0, one below the lower bound on dim 1.
    _fake(
        monkeypatch,
        means={2: [[1.5, 0.5, 0.5], [0.5, -0.5, 0.5]]},
        covariances={2: np.stack([cov, cov])},
    )
    low, high = np.array([0.03, -2.0]), np.array([0.2, 3.0])
    teacher = ALPGMMTeacher(low, high, rng=8, fit_rate=10, k_max=2, random_fraction=0.0)
    _past_bootstrap(teacher)
    samples = [teacher.sample() for _ in range(2000)]
    tasks = np.asarray([s.task for s in samples])
    assert tasks.shape == (2000, 2)
    assert np.all(tasks >= low) and np.all(tasks <= high)
    first = tasks[[s.component == 0 for s in samples]]
    second = tasks[[s.component == 1 for s in samples]]
    # Clipped (many exactly on the bound), not redrawn until inside.
    assert np.mean(first[:, 0] == high[0]) > 0.99
    assert np.mean(second[:, 1] == low[1]) > 0.99


# -- behaviour -------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
def test_teacher_concentrates_on_the_learnable_region(seed: int) -> None:
    """A synthetic student improves only where x < 0.3 (30% of the space); elsewhere it always
    fails. After the bootstrap the teacher should mostly sample where progress happens."""
    teacher = ALPGMMTeacher([0.0, 0.0], [1.0, 1.0], rng=seed, fit_rate=100)
    practice = 0
    in_region: list[bool] = []
    for _ in range(1500):
        task = teacher.sample_task()
        learnable = bool(task[0] < 0.3)
        reward = min(1.0, practice / 1500) if learnable else 0.0
        practice += learnable
        in_region.append(learnable)
        teacher.update(task, reward)
    share = np.asarray(in_region)
    assert 0.15 < share[:100].mean() < 0.45  # bootstrap: about the region's area
    assert share[500:].mean() > 0.6  # taught: most tasks where the student learns
    gmm = teacher.gmm
    assert gmm is not None
    top = int(np.argmax(gmm.alp_means))
    assert gmm.means[top, 0] < 0.3  # the highest-ALP Gaussian sits in the learnable region


# -- persistence -----------------------------------------------------------------------------


@pytest.mark.parametrize("bit_generator", [np.random.PCG64, np.random.MT19937])
def test_state_round_trip_continues_identically(bit_generator: type[np.random.BitGenerator]) -> None:
    kwargs: dict[str, Any] = {"fit_rate": 20, "k_max": 5, "nn_rebuild_every": 16}
    a = ALPGMMTeacher([0.0, -1.0], [1.0, 1.0], rng=np.random.Generator(bit_generator(11)), **kwargs)
    _feed(a, 50)  # past two fits, mid-way to the third
    saved = json.loads(json.dumps(a.state_dict()))  # must be plain JSON
    b = ALPGMMTeacher([0.0, -1.0], [1.0, 1.0], rng=np.random.Generator(bit_generator(999)), **kwargs)
    b.load_state_dict(saved)
    assert b.n_updates == 50 and b.gmm is not None and a.gmm is not None
    np.testing.assert_array_equal(b.gmm.means, a.gmm.means)
    for _ in range(60):  # through the refits at 60, 80 and 100
        ta, tb = a.sample_task(), b.sample_task()
        np.testing.assert_array_equal(ta, tb)
        reward = float(ta[0] > 0.5)
        assert a.update(ta, reward) == b.update(tb, reward)
    assert a.state_dict() == b.state_dict()


def test_state_from_other_settings_is_refused() -> None:
    a = ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=20)
    _feed(a, 5)
    b = ALPGMMTeacher([0.0], [2.0], rng=0, fit_rate=20)
    with pytest.raises(CheckpointError, match="high"):
        b.load_state_dict(a.state_dict())
    state = a.state_dict()
    del state["rewards"]
    with pytest.raises(CheckpointError, match="malformed"):
        ALPGMMTeacher([0.0], [1.0], rng=0, fit_rate=20).load_state_dict(state)


# -- input checks ----------------------------------------------------------------------------


def test_rewards_must_be_in_unit_interval() -> None:
    teacher = ALPGMMTeacher([0.0], [1.0], rng=0)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(CurriculumError, match=r"\[0, 1\]"):
            teacher.update([0.5], bad)
    assert teacher.n_updates == 0


def test_tasks_must_match_the_space() -> None:
    teacher = ALPGMMTeacher([0.0, 0.0], [1.0, 1.0], rng=0)
    with pytest.raises(CurriculumError, match="2 finite numbers"):
        teacher.update([0.5], 0.0)
    with pytest.raises(CurriculumError, match="outside the bounds"):
        teacher.update([0.5, 1.2], 0.0)
    teacher.update([1.0, 0.0], 1.0)  # the bounds themselves are inside
    assert teacher.n_updates == 1


@pytest.mark.parametrize(
    ("low", "high", "kwargs", "match"),
    [
        ([0.0], [0.0], {}, "low < high"),
        ([0.0, 1.0], [1.0], {}, "one length"),
        ([0.0], [1.0], {"k_min": 5, "k_max": 3}, "k_min <= k_max"),
        ([0.0], [1.0], {"fit_rate": 5, "k_max": 10}, "cannot exceed fit_rate"),
        ([0.0], [1.0], {"random_fraction": 1.2}, "random_fraction"),
    ],
)
def test_bad_settings_raise(low: list[float], high: list[float], kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(CurriculumError, match=match):
        ALPGMMTeacher(low, high, rng=0, **kwargs)


def test_scale_return_maps_and_clips() -> None:
    assert scale_return(5.0, 0.0, 10.0) == pytest.approx(0.5)
    assert scale_return(-3.0, 0.0, 10.0) == 0.0 and scale_return(30.0, 0.0, 10.0) == 1.0
    with pytest.raises(CurriculumError):
        scale_return(1.0, 2.0, 2.0)
