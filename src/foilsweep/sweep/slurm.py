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
"""

from __future__ import annotations

from typing import Any

__all__ = ["SLURM_DEFAULTS", "slurm_cluster"]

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
