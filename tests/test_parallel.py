"""Parallel episodes: bad requests, serial semantics, Ray workers giving the serial result, a
crashed worker's episode retried, and a two-node cluster on this machine."""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from skillchain.errors import UsageError
from skillchain.parallel import Parallel, ParallelError, _check_reachable, map_seeds


class Squares:
    """A worker without a simulator: an episode's result is its seed squared.

    Args:
        crash_once: The first episode run outside the process ``driver`` kills its process,
            once (this file says it happened, and which seed).
        driver: The test's process id.
        driver_delay: Seconds each episode takes in the test's process (the driver's share
            of an embedded run), so that Ray's worker gets episodes too.
    """

    def __init__(self, crash_once: Path | None = None, driver: int = -1, driver_delay: float = 0.0) -> None:
        self.crash_once, self.driver, self.driver_delay = crash_once, driver, driver_delay
        self.closed = False

    def run(self, seed: int) -> int:
        if os.getpid() == self.driver:
            time.sleep(self.driver_delay)
        elif self.crash_once is not None and not self.crash_once.exists():
            self.crash_once.write_text(str(seed))
            os._exit(1)  # the worker process dies mid-episode
        return seed * seed

    def close(self) -> None:
        self.closed = True


def test_bad_worker_counts_are_refused() -> None:
    with pytest.raises(UsageError, match="at least 1"):
        Parallel(0)
    with pytest.raises(UsageError, match="--address"):
        Parallel((os.cpu_count() or 1) + 1)
    assert Parallel((os.cpu_count() or 1) + 1, address="127.0.0.1:1").workers > 1  # a cluster may


def test_unreachable_address_fails_fast() -> None:
    start = time.perf_counter()
    with pytest.raises(ParallelError, match="no Ray cluster answers"):
        _check_reachable("127.0.0.1:1")
    assert time.perf_counter() - start < 30


def test_serial_map_runs_in_this_process_in_order() -> None:
    seen: list[tuple[int, int]] = []
    mapped = map_seeds(
        Squares, [3, 1, 2], Parallel(1), progress=False, on_result=lambda i, r: seen.append((i, r))
    )
    assert mapped.results == [9, 1, 4] and mapped.retries == [] and seen == [(0, 9), (1, 1), (2, 4)]


@pytest.fixture
def no_ray_address(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    yield


@pytest.mark.timeout(300)
def test_workers_give_the_serial_results_and_retry_a_crashed_episode(
    tmp_path: Path, no_ray_address: None
) -> None:
    seeds = list(range(60))
    crashed = tmp_path / "crashed"
    factory = functools.partial(Squares, crashed, os.getpid(), 0.5)
    arrived: list[int] = []
    mapped = map_seeds(factory, seeds, Parallel(2), progress=False, on_result=lambda i, _r: arrived.append(i))
    assert mapped.results == [s * s for s in seeds]  # in seed order, none missing
    assert sorted(arrived) == list(range(len(seeds)))  # each reported once
    # The Ray worker died in its first episode; that episode ran again (on a fresh worker or in
    # the driver) and the retry is reported.
    assert [r.seed for r in mapped.retries] == [int(crashed.read_text())]


class Failing:
    """A worker whose every episode raises (a bug, not a crash)."""

    def run(self, seed: int) -> int:
        raise ValueError(f"episode {seed} failed")

    def close(self) -> None:
        pass


@pytest.mark.timeout(300)
def test_an_episode_that_raises_in_the_driver_fails_the_parallel_run(no_ray_address: None) -> None:
    with pytest.raises(ValueError, match="episode 0 failed"):
        map_seeds(Failing, [0, 1, 2], Parallel(2), progress=False)


@pytest.mark.timeout(120)
def test_an_embedded_session_stops_every_process_it_started(no_ray_address: None) -> None:
    import ray
    from ray._private import worker as ray_worker

    from skillchain.parallel import ray_session

    with ray_session(Parallel(2)):
        assert ray.is_initialized()
        node = ray_worker._global_node
        started = [info.process for infos in node.all_processes.values() for info in infos]
        assert started  # the GCS, the raylet, the monitor, ...
    assert not ray.is_initialized()
    assert all(process.poll() is not None for process in started)
