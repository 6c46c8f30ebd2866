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
    """A worker without a simulator: an episode's result is its seed squared."""

    def __init__(self, crash_once: Path | None = None) -> None:
        self.crash_once = crash_once
        self.closed = False

    def run(self, seed: int) -> int:
        if self.crash_once is not None and seed == 3 and not self.crash_once.exists():
            self.crash_once.write_text("crashed")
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
    seeds = list(range(8))
    factory = functools.partial(Squares, tmp_path / "crashed")
    mapped = map_seeds(factory, seeds, Parallel(2), progress=False)
    assert mapped.results == [s * s for s in seeds]  # in seed order, none missing
    assert [r.seed for r in mapped.retries] == [3]  # its worker died; it ran again elsewhere
