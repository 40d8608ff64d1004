"""The SLURM recipe: a dask-jobqueue SLURMCluster of single-core workers for ``run_sweep(client=...)``.

No cluster code of our own: this only picks defaults that suit sweep points (one point per single-threaded
worker, numba and BLAS kept to one thread) and hands everything else to :class:`dask_jobqueue.SLURMCluster`.

Recipe (also ``foilsweep sweep CONFIG --slurm JOBS --slurm-option queue=short ...``)::

    from dask.distributed import Client
    from foilsweep.sweep import run_sweep
    from foilsweep.sweep.slurm import slurm_cluster

    cluster = slurm_cluster(jobs=20, queue="short", walltime="04:00:00", account="myproject")
    with Client(cluster) as client:
        run_sweep("config/examples/resonance_mu.yaml", client=client)
    cluster.close()

Run it on the login node (or in a small job of its own): the scheduler lives in that process, the workers in
the submitted jobs. The workers write their points into the cube, and load the numba cache, so both must be
on a file system the jobs see (for the cache the package's ``__pycache__`` in a shared home is fine; else set
``NUMBA_CACHE_DIR``); the sweep compiles the kernels once in the client process before any worker starts.
If the client dies, run the same command again: the cube resumes.

:func:`slurm_client` is what ``foilsweep sweep --slurm`` starts (through
:class:`foilsweep.sweep.executor.Executor`; :func:`run_on_slurm` from Python): it checks the job script with
``sbatch --test-only`` before submitting, prints each worker job's id and every change of its state (with
squeue's reason while it pends, e.g. ``Resources``, ``Priority``, ``QOSMaxJobsPerUserLimit``), and gives up
with :class:`SlurmStartError` when no worker has joined within ``start_timeout`` seconds
(:data:`START_TIMEOUT`, ``--slurm-start-timeout``), cancelling the jobs it submitted.
"""

from __future__ import annotations

import getpass
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from ._errors import SweepError

__all__ = [
    "SLURM_DEFAULTS",
    "START_TIMEOUT",
    "SlurmStartError",
    "WorkerJobs",
    "run_on_slurm",
    "slurm_client",
    "slurm_cluster",
]

#: Seconds ``foilsweep sweep --slurm`` waits for the first worker job to join before it gives up.
START_TIMEOUT = 600.0

SLURM_DEFAULTS: dict[str, Any] = {
    "cores": 1,
    "processes": 1,
    "memory": "2GiB",
    "walltime": "04:00:00",
    "job_name": "foilsweep",
    # One thread per worker: a point is a serial compiled loop, extra threads only contend.
    "job_script_prologue": ["export OMP_NUM_THREADS=1", "export NUMBA_NUM_THREADS=1"],
}


def slurm_cluster(jobs: int = 0, **options: Any):
    """A :class:`dask_jobqueue.SLURMCluster` with sweep-friendly defaults, scaled to ``jobs`` jobs.

    Parameters
    ----------
    jobs
        SLURM jobs to submit now (each one worker); 0 submits nothing (``cluster.scale`` or ``adapt`` later).
    **options
        Any SLURMCluster keyword (``queue``, ``account``, ``walltime``, ``memory``, ``job_extra_directives``,
        ...); they override :data:`SLURM_DEFAULTS`.
    """
    import dask
    from dask_jobqueue import SLURMCluster

    kwargs = {**SLURM_DEFAULTS, **options}
    kwargs.setdefault("scheduler_options", {"dashboard_address": ":0"})
    # as for local clusters: one point per worker at a time, so a crashing point takes no neighbour with it
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = SLURMCluster(**kwargs)
    if jobs:
        cluster.scale(jobs=jobs)
    return cluster


class SlurmStartError(SweepError):
    """No worker job could be submitted, or none started in time; the message says what SLURM said."""


def _stderr(line: str) -> None:
    print(f"foilsweep: {line}", file=sys.stderr, flush=True)


def check_job_script(cluster) -> None:
    """Refuse a worker job SLURM would reject (unknown partition or account, more CPUs or memory than any
    node has, ...) before submitting it: ``sbatch --test-only`` on the cluster's job script."""
    try:
        result = subprocess.run(
            ["sbatch", "--test-only"], input=cluster.job_script(), capture_output=True, text=True, timeout=60
        )
    except FileNotFoundError as exc:
        raise SlurmStartError("no sbatch here: run --slurm where SLURM's commands are") from exc
    if result.returncode != 0:
        said = " ".join((result.stderr or result.stdout).split())
        raise SlurmStartError(f"SLURM refuses the worker job: {said}")


def squeue_states(job_ids: list[str]) -> dict[str, tuple[str, str]]:
    """State and reason of each job squeue still lists, e.g. ``{"12": ("PENDING", "Resources")}``."""
    if not job_ids:
        return {}
    result = subprocess.run(
        ["squeue", "-h", "--states=all", "-u", getpass.getuser(), "-o", "%i|%T|%r"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    if result.returncode != 0:
        said = " ".join(result.stderr.split())
        raise subprocess.SubprocessError(said or f"squeue exited with {result.returncode}")
    states = {}
    for line in result.stdout.splitlines():
        job, _, rest = line.partition("|")
        state, _, reason = rest.partition("|")
        if job.strip() in job_ids:
            states[job.strip()] = (state.strip(), reason.strip())
    return states


class WorkerJobs:
    """Where a dask-jobqueue cluster's worker jobs are: their ids, and every change of their SLURM state.

    ``poll()`` reports (through ``report``) each job id once it is known and each change of state, with the
    reason while a job pends; ``watch()`` does that every ``interval`` seconds in a thread until ``stop()``.
    """

    def __init__(self, cluster, report: Callable[[str], None] = _stderr, interval: float = 15.0):
        self.cluster, self.report, self.interval = cluster, report, interval
        self.states: dict[str, tuple[str, str]] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def job_ids(self) -> list[str]:
        jobs = list(getattr(self.cluster, "workers", {}).values())
        return [str(job.job_id) for job in jobs if getattr(job, "job_id", None)]

    def describe(self) -> str:
        if not self.states:
            ids = self.job_ids()
            if ids:
                return f"job {', '.join(ids)}, state unknown"
            return "no job id yet (sbatch has not answered)"
        return ", ".join(f"job {job} {_state_text(*state)}" for job, state in sorted(self.states.items()))

    def poll(self) -> dict[str, tuple[str, str]]:
        ids = self.job_ids()
        try:
            now = squeue_states(ids)
        except (OSError, subprocess.SubprocessError) as exc:
            self.report(f"squeue failed: {exc}")
            return self.states
        for job in ids:
            state = now.get(job, ("gone from squeue", ""))
            if job not in self.states:
                self.report(f"SLURM worker job {job} submitted: {_state_text(*state)}")
            elif state != self.states[job]:
                self.report(f"SLURM worker job {job}: {_state_text(*state)}")
            self.states[job] = state
        return self.states

    def wait_for_worker(self, client, timeout: float = START_TIMEOUT, interval: float = 2.0) -> None:
        """Return once a worker has joined ``client``'s scheduler; report the jobs meanwhile; raise
        :class:`SlurmStartError` (with each job's state and reason) after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            self.poll()
            if client.scheduler_info().get("workers"):
                return
            if time.monotonic() >= deadline:
                raise SlurmStartError(
                    f"no SLURM worker joined within {timeout:g} s ({self.describe()}); jobs cancelled. "
                    "Check the partition, walltime and memory (--slurm-option), or allow longer with "
                    "--slurm-start-timeout"
                )
            time.sleep(interval)

    def watch(self) -> WorkerJobs:
        def loop():
            while not self._stop.wait(self.interval):
                self.poll()

        self._thread = threading.Thread(target=loop, name="foilsweep-slurm-watch", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=self.interval + 5)


def _state_text(state: str, reason: str) -> str:
    return f"{state} ({reason})" if reason and reason != "None" else state


@contextmanager
def slurm_client(
    jobs: int,
    options: dict[str, Any] | None = None,
    start_timeout: float = START_TIMEOUT,
    report: Callable[[str], None] | None = None,
) -> Iterator[Any]:
    """A ``dask.distributed.Client`` on ``jobs`` SLURM worker jobs, once the first has joined.

    Checks the job script (``sbatch --test-only``) before submitting, reports each job and each change of
    its state through ``report`` (default: ``foilsweep:`` lines on stderr), and raises
    :class:`SlurmStartError` with the jobs' states when none has joined within ``start_timeout`` seconds.
    The jobs are cancelled on every way out (the end, an error, Ctrl-C, the start timeout). Used by
    :class:`foilsweep.sweep.executor.Executor` (``--slurm``).
    """
    from dask.distributed import Client

    cluster = slurm_cluster(jobs=0, **(options or {}))
    watcher = WorkerJobs(cluster, report=report or _stderr)
    try:
        check_job_script(cluster)
        cluster.scale(jobs=jobs)
        with Client(cluster) as client:
            watcher.wait_for_worker(client, timeout=start_timeout)
            watcher.watch()
            yield client
    finally:
        watcher.stop()
        cluster.close()


def run_on_slurm(
    config,
    jobs: int,
    options: dict[str, Any] | None = None,
    start_timeout: float = START_TIMEOUT,
    report: Callable[[str], None] = _stderr,
    **run_options: Any,
):
    """Run a sweep on ``jobs`` SLURM worker jobs (``foilsweep sweep --slurm``), reporting where they are.

    ``options`` are :func:`slurm_cluster` keywords; ``run_options`` go to :func:`foilsweep.sweep.run_sweep`.
    Returns the cube's path. The jobs are submitted once the run knows it has points to compute (after
    the lock, the resume decision and the warm-up), and cancelled at the end, also on failure.
    """
    from .executor import Executor, SlurmJobs
    from .run import run_sweep

    slurm = SlurmJobs(jobs, dict(options or {}), start_timeout, report)
    return run_sweep(config, executor=Executor(workers=run_options.pop("workers", None), slurm=slurm),
                     **run_options)  # fmt: skip
