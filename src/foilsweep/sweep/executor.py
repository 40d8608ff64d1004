"""Where a sweep's points run: one context that starts the dask client a run needs and always stops it.

An :class:`Executor` says where: this process (``scheduler="synchronous"``), ``workers`` threads of this
process (``scheduler="threads"``: the compiled kernel releases the GIL, so the points run in parallel with
no cluster to start and no worker process to import and load the kernels again), a local cluster of worker
processes (the default, ``workers`` of them), a running scheduler (``scheduler=ADDRESS``), SLURM worker jobs
through dask-jobqueue (``slurm=SlurmJobs(...)``, :mod:`foilsweep.sweep.slurm`) or a client the caller made
(``client=``, left open). ``with executor.start() as client:`` yields the ``dask.distributed.Client`` (None
when synchronous, a :class:`LocalThreads` for threads) and closes what it started on every way out: the end
of the run, an error, Ctrl-C, a SLURM start that times out (its jobs cancelled).
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from ._errors import SweepError
from .slurm import START_TIMEOUT

__all__ = ["SYNCHRONOUS", "THREADS", "Executor", "LocalThreads", "SlurmJobs"]

#: ``scheduler=`` value that runs every point in this process (debugging, tests)
SYNCHRONOUS = "synchronous"
#: ``scheduler=`` value that runs the points on ``workers`` threads of this process (no dask)
THREADS = "threads"


@dataclass(frozen=True)
class SlurmJobs:
    """``jobs`` single-core SLURM worker jobs: :func:`foilsweep.sweep.slurm.slurm_cluster` ``options``; give
    up (cancelling them) when no worker has joined within ``start_timeout`` seconds; ``report`` (a line
    each, default stderr) says where the jobs are."""

    jobs: int
    options: Mapping[str, Any] = field(default_factory=dict)
    start_timeout: float = START_TIMEOUT
    report: Callable[[str], None] | None = None  # None: foilsweep: lines on stderr


@dataclass(frozen=True)
class Executor:
    """Where a run's points go; the first of ``client``, ``slurm``, ``scheduler`` given decides, else a
    local cluster of ``workers`` processes (default: the machine's cores)."""

    workers: int | None = None
    scheduler: str | None = None
    client: Any = None
    slurm: SlurmJobs | None = None

    def __post_init__(self):
        w = self.workers
        if w is not None and (not isinstance(w, int) or isinstance(w, bool) or w < 1):
            raise SweepError(f"workers must be a positive integer, got {w!r}")

    @property
    def synchronous(self) -> bool:
        """Every point in this process, no dask."""
        return self.client is None and self.slurm is None and self.scheduler == SYNCHRONOUS

    @property
    def threaded(self) -> bool:
        """The points on ``workers`` threads of this process, no dask."""
        return self.client is None and self.slurm is None and self.scheduler == THREADS

    @property
    def cores(self) -> int:
        """The workers a run sizes memory for: ``workers`` or the machine's cores."""
        return self.workers or os.cpu_count() or 1

    @contextmanager
    def start(self) -> Iterator[Any]:
        """Yield the client to submit points to (None when synchronous, a :class:`LocalThreads` for threads);
        close what was started here on every exit, exceptions and KeyboardInterrupt included; a caller's
        ``client`` is left open."""
        if self.client is not None:
            yield self.client
        elif self.slurm is not None:
            from .slurm import slurm_client

            spec = self.slurm
            with slurm_client(spec.jobs, dict(spec.options), spec.start_timeout, spec.report) as client:
                yield client
        elif self.scheduler == SYNCHRONOUS:
            yield None
        elif self.scheduler == THREADS:
            from threadpoolctl import threadpool_limits

            # One BLAS thread for the whole run: simulate() limits BLAS per call, but threadpoolctl's limits
            # are process-wide, so a point ending would otherwise lift the limit under the other threads.
            with threadpool_limits(limits=1, user_api="blas"):
                pool = LocalThreads(self.cores)
                try:
                    yield pool
                finally:
                    pool.stop()
        elif self.scheduler:
            from dask.distributed import Client

            with Client(self.scheduler) as client:
                yield client
        else:
            with _local_client(self.cores) as client:
                yield client


@contextmanager
def _local_client(workers: int) -> Iterator[Any]:
    import dask
    from dask.distributed import Client, LocalCluster

    # One point at a time per worker: a point that kills its worker then takes no queued neighbour with
    # it, and a point costs so much more than a scheduler round trip that nothing is lost.
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        )
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


_FINISHED = object()


class LocalThreads:
    """``workers`` threads of this process that share out tasks (the executor of ``scheduler="threads"``).

    :meth:`imap` runs ``work(item)`` for every item, ``workers`` at a time, each a generator whose results
    come back (in this thread) as they are produced. The threads are daemons and check :meth:`stop` between
    results: an error, Ctrl-C or the end of the run stops them starting anything more, and a point still in
    the compiled kernel cannot hold up the exit of the process (nor can it write anything: the caller, not
    the threads, writes the results).
    """

    def __init__(self, workers: int):
        self.workers = workers
        self._stopped = threading.Event()

    def stop(self) -> None:
        """No thread starts another task or produces another result."""
        self._stopped.set()

    def imap(self, work: Callable[[Any], Iterable[Any]], items: Iterable[Any]) -> Iterator[Any]:
        """Yield every result of ``work(item)`` for each of ``items`` (consumed lazily, under a lock), in the
        order they are produced; an exception in a thread is raised here, after which the others stop."""
        source, taking = iter(items), threading.Lock()
        results: queue.Queue = queue.Queue()

        def next_item():
            with taking:
                return next(source, _FINISHED)

        def thread():
            try:
                while not self._stopped.is_set():
                    item = next_item()
                    if item is _FINISHED:
                        break
                    for result in work(item):
                        results.put((True, result))
                        if self._stopped.is_set():
                            break
            except BaseException as exc:  # noqa: BLE001 - handed to the consumer, which raises it
                results.put((False, exc))
            finally:
                results.put((None, None))

        threads = [
            threading.Thread(target=thread, name=f"foilsweep-worker-{i}", daemon=True)
            for i in range(self.workers)
        ]
        for t in threads:
            t.start()
        running = len(threads)
        try:
            while running:
                ok, value = results.get()
                if ok is None:
                    running -= 1
                elif ok:
                    yield value
                else:
                    raise value
        finally:
            self.stop()
