"""Episodes in parallel on Ray: one laptop's cores or a cluster, the same results as serial.

``--workers 1`` (the default everywhere) runs in this process without Ray, exactly as before.
With more, :func:`map_seeds` starts Ray (embedded on this machine, or joined to a cluster at
``--address`` / ``RAY_ADDRESS``), builds one worker per CPU (each builds its scene and loads its
policies once) and hands each worker seeds from the same list the serial path would walk. The
results come back in seed order, so a summary over them is the serial one. A Ray worker that
dies mid-episode is replaced and its episode retried once on the new one; the retry is
reported, never a silently short result.

On this machine (embedded Ray) the driver is one of the workers: it runs episodes from the
first second, in a thread, while Ray starts the others (``num_cpus`` = workers − 1, no
dashboard). Ray's start-up (processes, imports, each worker's build: some 4-5 s here) is then
hidden behind useful work instead of added to the wall time. The driver's own episodes are as
exposed to a crash of its process as a serial run's. Joined to a cluster, every worker is a
Ray worker: the driver's machine may have no CPU to spare.

Ray's session directory goes under a short temporary path: AF_UNIX socket paths are limited to
about 107 bytes, and a run folder's path can be longer. Its logs are linked from the run's
folder when there is one.
"""

from __future__ import annotations

import os
import socket
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, Protocol, TypeVar

from tqdm import tqdm

from skillchain.errors import SkillchainError, UsageError

R = TypeVar("R")

CONNECT_TIMEOUT_S = 10.0
"""How long a cluster address may take to answer before ``--address`` is refused."""


class ParallelError(SkillchainError):
    """A parallel run could not start, or lost an episode twice."""


class EpisodeWorker(Protocol[R]):  # type: ignore[misc]
    """Runs episodes by seed; built once per worker (its scene and policies live as long)."""

    def run(self, seed: int) -> R:
        """One episode from ``seed``; its result must not depend on earlier episodes."""
        ...

    def close(self) -> None:
        """Frees the worker's scene."""
        ...


@dataclass(frozen=True)
class Parallel:
    """Where episodes run: ``workers`` processes, on this machine or a Ray cluster.

    Attributes:
        workers: Worker processes; 1 runs in this process, without Ray.
        address: A Ray cluster to join (``host:port``, ``ray://…`` or ``auto``); None: the
            ``RAY_ADDRESS`` environment variable, else an embedded local Ray.
        log_dir: A folder to link Ray's logs from (``ray_logs``), e.g. the run folder.
    """

    workers: int = 1
    address: str | None = None
    log_dir: Path | None = None

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise UsageError(f"--workers {self.workers}: give at least 1 (1 runs in this process)")
        if self.workers > 1 and self.cluster_address() is None and self.workers > (os.cpu_count() or 1):
            raise UsageError(
                f"--workers {self.workers}: this machine has {os.cpu_count()} CPUs; use at most that "
                "many, or join a cluster with --address (or RAY_ADDRESS)"
            )

    def cluster_address(self) -> str | None:
        """The cluster to join, if any (``address``, else ``RAY_ADDRESS``)."""
        return self.address or os.environ.get("RAY_ADDRESS") or None

    def check(self) -> Parallel:
        """Fails now, before any scene is built, if the cluster to join does not answer."""
        address = self.cluster_address()
        if not self.serial and address is not None:
            _check_reachable(address)
        return self

    @property
    def serial(self) -> bool:
        """Runs in this process (one worker, no cluster)."""
        return self.workers == 1 and self.address is None


SERIAL = Parallel()
"""One worker, in this process: the default of every function that takes a :class:`Parallel`."""


@dataclass
class Retry:
    """An episode that lost its worker and ran again on another."""

    seed: int
    error: str


@dataclass
class Mapped(Generic[R]):
    """Results in seed order, the episodes that had to be retried, and where each ran
    (``"here"``: this process; ``"ray-<k>"``: the k-th Ray worker started)."""

    results: list[R]
    retries: list[Retry] = field(default_factory=list)
    ran_on: list[str] = field(default_factory=list)


def _check_reachable(address: str) -> None:
    """Fails within :data:`CONNECT_TIMEOUT_S` if ``host:port`` does not accept a connection
    (Ray itself would retry for minutes)."""
    if address == "auto":  # Ray finds the cluster itself
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        with socket.create_connection((host or "127.0.0.1", int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except (OSError, ValueError) as exc:
        raise ParallelError(f"--address {address}: no Ray cluster answers there ({exc})") from None


@contextmanager
def ray_session(parallel: Parallel, num_cpus: int | None = None) -> Iterator[None]:
    """Ray, started for ``parallel`` (embedded) or joined (a cluster), shut down after.

    Args:
        parallel: The workers, and where.
        num_cpus: CPUs of an embedded Ray (default ``parallel.workers``).

    Raises:
        ParallelError: The cluster at the address does not answer.
    """
    import ray

    address = parallel.cluster_address()
    quiet: dict[str, Any] = {"log_to_driver": False, "logging_level": "ERROR", "include_dashboard": False}
    if address is not None:
        _check_reachable(address)
        try:
            ctx = ray.init(address=address, **quiet)
        except (ConnectionError, RuntimeError, TimeoutError) as exc:
            raise ParallelError(f"--address {address}: could not join the Ray cluster ({exc})") from None
    else:
        # Short, so that Ray's AF_UNIX socket paths stay under the 107-byte limit.
        temp = tempfile.mkdtemp(prefix="ray", dir="/tmp" if Path("/tmp").is_dir() else None)
        # Ray starts its workers at niceness 15: behind any other busy process (a test on the
        # other core) they crawl, 20-50x slower here. Ours are the work, not a background job.
        # address "local": a new instance, even if a `ray start` cluster runs on this machine.
        ctx = ray.init(
            address="local",
            num_cpus=parallel.workers if num_cpus is None else num_cpus,
            _temp_dir=temp,
            _system_config={"worker_niceness": 0},
            **quiet,
        )
    try:
        session = getattr(ctx, "address_info", {}).get("session_dir")
        if parallel.log_dir is not None and session:
            _link_logs(parallel.log_dir, Path(session) / "logs")
        yield
    finally:
        if address is None:
            _stop_autoscaler_monitor()
        ray.shutdown()


def _stop_autoscaler_monitor() -> None:
    """Kills an embedded Ray's autoscaler monitor, which has nothing to scale here.

    ``ray.shutdown`` stops the GCS before the monitor, whose SIGTERM handler then spends Ray's
    one-second grace period reporting to the stopped GCS: a second of every parallel run's wall
    time (measured: 1.0 of 1.15 s of shutdown). Ray 2.61 offers no public switch for it
    (``ray start --no-monitor`` only), so this reads the node's process table, and does nothing
    if that is not where it was.
    """
    try:
        from ray._private import ray_constants
        from ray._private import worker as ray_worker

        node = ray_worker._global_node
        infos: list[Any] = (
            list(node.all_processes.get(ray_constants.PROCESS_TYPE_MONITOR, [])) if node else []
        )
    except (ImportError, AttributeError):  # pragma: no cover - another Ray version
        return
    for info in infos:
        if info.process.poll() is None:
            info.process.kill()  # SIGKILL: no handler, no report to the GCS
            info.process.wait(timeout=5)


def _link_logs(folder: Path, logs: Path) -> None:
    """Links Ray's log folder from ``folder`` as ``ray_logs`` (replacing an older link)."""
    link = folder / "ray_logs"
    folder.mkdir(parents=True, exist_ok=True)
    if link.is_symlink():
        link.unlink()
    if not link.exists():
        link.symlink_to(logs, target_is_directory=True)


def _actor_class() -> Any:
    """The Ray actor that holds one worker (defined on first use: importing Ray is slow)."""
    import ray

    @ray.remote(num_cpus=1, max_restarts=0)
    class EpisodeActor:
        def __init__(self, factory: Callable[[], EpisodeWorker[Any]]) -> None:
            _pin_threads()
            self.worker = factory()

        def run(self, seed: int) -> Any:
            return self.worker.run(seed)

        def where(self) -> tuple[str, int]:
            return ray.get_runtime_context().get_node_id(), os.getpid()

    return EpisodeActor


def _pin_threads() -> None:
    """One torch thread in every path: Ray's workers get ``OMP_NUM_THREADS=1``, and a policy's
    numbers must not depend on where its episode ran."""
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a dependency
        return
    torch.set_num_threads(1)


def map_seeds(
    factory: Callable[[], EpisodeWorker[R]],
    seeds: Sequence[int],
    parallel: Parallel,
    *,
    local: Callable[[], EpisodeWorker[R]] | None = None,
    desc: str = "episodes",
    progress: bool = True,
    on_result: Callable[[int, R], None] | None = None,
) -> Mapped[R]:
    """Runs ``factory().run(seed)`` for every seed, serially or on Ray workers.

    Args:
        factory: Builds a worker in another process (picklable: a top-level function or
            ``functools.partial``).
        seeds: Episode seeds, in the order of the results.
        parallel: How many workers, and where.
        local: Builds the worker that runs in this process (serially, or as the driver's share
            of an embedded parallel run), e.g. from policies already loaded here; default
            ``factory``.
        desc: The progress bar's label.
        progress: Show one progress bar (with ETA) in this process.
        on_result: Called with each seed's index and result as it arrives (one at a time).

    Raises:
        ParallelError: An episode lost its Ray worker twice.
    """
    _pin_threads()
    jobs = _Jobs(seeds, desc, progress, on_result)
    try:
        if parallel.serial:
            jobs.run_here(local or factory)
        elif parallel.cluster_address() is not None:
            with ray_session(parallel):
                _run_on_ray(jobs, factory, parallel.workers)
        else:
            here = threading.Thread(target=jobs.run_here, args=(local or factory,), daemon=True)
            here.start()  # the driver's share starts now; Ray's workers join when they are up
            try:
                with ray_session(parallel, num_cpus=parallel.workers - 1):
                    _run_on_ray(jobs, factory, parallel.workers - 1)
            except BaseException as exc:  # e.g. Ctrl-C: the driver's worker stops after its episode
                jobs.fail(exc)
                raise
            finally:
                here.join()
        return jobs.mapped()
    finally:
        jobs.close()


class _Jobs(Generic[R]):
    """The seeds still to run and the results so far, shared by the driver's worker thread and
    the Ray dispatch loop (a lock guards both, the bar and ``on_result``)."""

    def __init__(
        self,
        seeds: Sequence[int],
        desc: str,
        progress: bool,
        on_result: Callable[[int, R], None] | None,
    ) -> None:
        self.seeds = [int(s) for s in seeds]
        self.todo = list(range(len(self.seeds)))[::-1]  # popped from the end: seed order
        self.results: dict[int, R] = {}
        self.ran_on: dict[int, str] = {}
        self.retries: list[Retry] = []
        self.on_result = on_result
        self.lock = threading.RLock()  # on_result may read the results
        self.error: BaseException | None = None
        self.bar = tqdm(total=len(self.seeds), desc=desc, disable=not progress)

    def take(self) -> int | None:
        """The next episode's index, or None when none is left (or the run failed)."""
        with self.lock:
            return self.todo.pop() if self.todo and self.error is None else None

    def give_back(self, i: int) -> None:
        """Puts an episode back, to run next."""
        with self.lock:
            self.todo.append(i)

    def pending(self) -> bool:
        """Some episode has neither a result nor failed the run."""
        with self.lock:
            return self.error is None and len(self.results) < len(self.seeds)

    def deliver(self, i: int, result: R, worker: str) -> None:
        """Records an episode's result (and the worker it ran on), moves the bar, calls
        ``on_result``."""
        with self.lock:
            self.results[i] = result
            self.ran_on[i] = worker
            self.bar.update(1)
            if self.on_result is not None:
                self.on_result(i, result)

    def fail(self, error: BaseException) -> None:
        """Stops the run: nothing more is taken, and ``error`` is raised in the driver."""
        with self.lock:
            if self.error is None:
                self.error = error

    def run_here(self, build: Callable[[], EpisodeWorker[R]]) -> None:
        """Runs episodes in this process until none is left."""
        try:
            worker = build()
            try:
                while (i := self.take()) is not None:
                    self.deliver(i, worker.run(self.seeds[i]), "here")
            finally:
                worker.close()
        except BaseException as exc:  # raised again in the driver's main thread
            self.fail(exc)

    def mapped(self) -> Mapped[R]:
        """The results in seed order (raises the run's error, if any)."""
        if self.error is not None:
            raise self.error
        order = range(len(self.seeds))
        return Mapped([self.results[i] for i in order], self.retries, [self.ran_on[i] for i in order])

    def close(self) -> None:
        self.bar.close()


def _run_on_ray(jobs: _Jobs[R], factory: Callable[[], EpisodeWorker[R]], workers: int) -> None:
    """Feeds ``workers`` Ray workers from ``jobs`` until every episode has a result."""
    import ray
    from ray.exceptions import RayActorError

    actor_cls = _actor_class()
    blob = ray.put(factory)
    running: dict[Any, tuple[int, Any]] = {}
    tried: set[int] = set()
    names: dict[Any, str] = {}

    def submit(actor: Any | None) -> None:
        i = jobs.take()
        if i is not None:  # a new worker only for an episode (the driver may have run them all)
            if actor is None:
                actor = actor_cls.remote(blob)
                names[actor] = f"ray-{len(names)}"
            running[actor.run.remote(jobs.seeds[i])] = (i, actor)

    for _ in range(workers):
        submit(None)
    while running and jobs.pending():
        done, _ = ray.wait(list(running), num_returns=1, timeout=1.0)
        if not done:
            continue  # a second to notice a failed driver worker
        i, actor = running.pop(done[0])
        try:
            result = ray.get(done[0])
        except RayActorError as exc:
            if i in tried:
                jobs.fail(ParallelError(f"episode seed {jobs.seeds[i]} lost its worker twice: {exc}"))
                return
            tried.add(i)
            jobs.retries.append(Retry(jobs.seeds[i], str(exc).splitlines()[0]))
            jobs.give_back(i)
            submit(None)  # a fresh worker for the retry and what follows
            continue
        except BaseException as exc:  # the episode raised: as serially, the run fails
            jobs.fail(exc)
            return
        jobs.deliver(i, result, names[actor])
        submit(actor)


def placement(parallel: Parallel) -> list[tuple[str, int]]:
    """Where each of ``parallel.workers`` workers runs (node id, pid): a check of the cluster.

    Starts and stops Ray; the workers build nothing.
    """
    import ray

    with ray_session(parallel):
        actors = [_actor_class().remote(_NoWorker) for _ in range(parallel.workers)]
        out: list[tuple[str, int]] = ray.get([a.where.remote() for a in actors])
        return out


class _NoWorker:
    """A worker that runs nothing (for :func:`placement`)."""

    def run(self, seed: int) -> int:
        return seed

    def close(self) -> None:
        pass


def overhead(parallel: Parallel, tasks: int = 200) -> dict[str, float]:
    """Ray's start-up time and time per task at zero work, for the scaling benchmark."""
    import ray

    start = time.perf_counter()
    with ray_session(parallel):
        actors = [_actor_class().remote(_NoWorker) for _ in range(parallel.workers)]
        ray.get([a.where.remote() for a in actors])
        up = time.perf_counter() - start
        t = time.perf_counter()
        ray.get([actors[k % len(actors)].run.remote(k) for k in range(tasks)])
        per_task = (time.perf_counter() - t) / tasks
    return {"startup_s": up, "per_task_ms": 1e3 * per_task, "tasks": tasks}
