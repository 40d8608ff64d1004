"""Running a sweep: prepare or resume the cube, fan the points out on dask, write each as it finishes."""

from __future__ import annotations

import contextlib
import datetime as _dt
import math
import numbers
import operator
import os
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import CubeDamagedError, CubeLockedError, SweepError, TooLargeError
from .config import Grid, Point, _jsonable, expand_grid, load_config, normalize_config
from .cost import PointCost, estimate_counts
from .cube import (
    CONVERGED,
    FAILED,
    PENDING,
    CubeWriter,
    consolidate,
    read_attrs,
    read_restart_state,
    read_status,
    update_attrs,
)
from .executor import Executor, LocalThreads
from .lock import CubeLock
from .points import PointFunction, decode_state, run_link, run_single, simulate_point, warm_up
from .progress import EVERY, Progress, format_duration
from .resume import RESUME, ConfigMismatchError, Decision, decide, prepare
from .size import check_fits

__all__ = [
    "CubeDamagedError",
    "CubeLockedError",
    "FailedPointsError",
    "RunOptions",
    "SweepError",
    "TooLargeError",
    "default_out",
    "plan_sweep",
    "run_sweep",
]


class FailedPointsError(SweepError):
    """Raised by ``run_sweep(strict=True)`` when the finished cube holds failed points."""

    def __init__(self, path: Path, failed: int, total: int):
        self.path, self.failed, self.total = path, failed, total
        super().__init__(f"{failed} of {total} points failed in {path} (strict mode)")


def default_out(config: dict) -> Path:
    """Where a sweep's cube goes without ``--out``: ``results/cubes/<name>.zarr`` (relative to the cwd)."""
    return Path("results") / "cubes" / f"{config['name']}.zarr"


def _as_config(config: dict | str | os.PathLike) -> dict:
    if isinstance(config, (str, os.PathLike)):
        return load_config(config)
    text = config.get("_text") if isinstance(config, dict) else None
    out = normalize_config(config)
    if text is None:  # a config given as a dict: the cube keeps it as YAML all the same
        import yaml

        raw = {k: v for k, v in config.items() if not str(k).startswith("_")}
        text = yaml.safe_dump(_jsonable(raw), sort_keys=False)
    out["_text"] = text
    return out


def estimate_seconds(config: dict, grid: Grid, pending: np.ndarray | None = None) -> PointCost:
    """Estimated single-core seconds from the measured cost table (:mod:`foilsweep.sweep.cost`): ``cap``
    and ``expected`` (with settle), for every simulation of the grid or, with ``pending`` (a boolean mask
    of the grid's shape), for the pending points. The cost depends only on A and mu_t, so the grid is
    priced from its axes: the points of each (A, mu_t) pair counted, never one by one."""
    A, mu_t = grid.coords["A"], grid.coords["mu_t"]
    if pending is None:
        each = _points_to_simulate(grid, None) / max(1, len(A) * len(mu_t))
        counts = np.full((len(A), len(mu_t)), each)
    else:
        ia, im = grid.dims.index("A"), grid.dims.index("mu_t")
        others = tuple(i for i in range(len(grid.dims)) if i not in (ia, im))
        counts = np.sum(pending, axis=others)
        if ia > im:
            counts = counts.T
    return estimate_counts(
        config, {(float(a), float(m)): counts[i, j] for i, a in enumerate(A) for j, m in enumerate(mu_t)}
    )


def measure_seconds_per_step(config: dict, grid: Grid) -> float:
    """Seconds per time step measured on one period of the grid's middle point, at the config's numerics.

    Compiles (or loads) the kernels first, so the figure is the steady cost; the state after one period
    from rest is cheaper than a settled chaotic one, so treat it as a lower bound.
    """
    from foilsweep.simulate import simulate

    from .points import simulate_arguments

    warm_up(config)
    point = grid.points[len(grid.points) // 2]
    kwargs = simulate_arguments({**config, "periods": 1}, point.parameters)
    start = time.perf_counter()
    simulate(**kwargs)
    return (time.perf_counter() - start) / config["numerics"]["steps_per_period"]


def plan_sweep(
    config: dict | str | os.PathLike,
    out: str | os.PathLike | None = None,
    workers: int | None = None,
    measure: bool = False,
    *,
    overwrite: bool = False,
    retry_failed: bool = False,
) -> dict[str, Any]:
    """What a run would do, without doing it (``foilsweep sweep --dry-run``).

    The decision about ``out`` is the run's own (:func:`foilsweep.sweep.resume.decide`, with the same
    ``overwrite`` and ``retry_failed``): a cube to resume is verified, and its damaged points count as
    pending, as the run will recompute them.

    Returns
    -------
    dict
        ``name, out, dims, shape, points, pending, state`` (new, overwrite: ..., resume: ..., refused: ...),
        ``steps_per_point``, ``seconds_per_point`` (estimated), ``core_seconds``, ``workers``, ``parallel``
        (how many of the workers the run can keep busy: at most its points, or its continuation chains),
        ``wall_seconds`` (the estimate divided over those).
    """
    config = _as_config(config)
    grid = expand_grid(config)
    out = Path(out) if out is not None else default_out(config)
    try:
        decision = decide(out, config, grid, overwrite=overwrite, retry_failed=retry_failed)
    except SweepError as exc:  # what the run would refuse with
        decision, state = None, _refusal(out, exc)
    else:
        grid, state = decision.grid, decision.describe()
    pending = decision.pending if decision else grid.size
    workers = workers or os.cpu_count() or 1
    estimate = estimate_seconds(config, grid)
    per_point = estimate["expected"] / max(1, grid.size)
    cap_per_point = estimate["cap"] / max(1, grid.size)
    basis = estimate["basis"]
    if measure:
        try:
            per_step = measure_seconds_per_step(config, grid)
        except Exception as exc:  # noqa: BLE001 - a dry run still reports the model's figure
            basis += f"; measuring failed: {type(exc).__name__}: {exc}"
        else:
            scale = (
                per_step
                * config["periods"]
                * config["numerics"]["steps_per_period"]
                / max(cap_per_point, 1e-30)
            )
            per_point, cap_per_point = per_point * scale, cap_per_point * scale
            basis += (
                f"; rescaled to {per_step * 1e6:.1f} us per step measured here over one period of the middle "
                "point"
            )
    to_run = _points_to_simulate(grid, decision.status if decision else None, out)
    return {
        "name": config["name"],
        "out": str(out),
        "dims": dict(zip(grid.dims, grid.shape, strict=True)),
        "points": grid.size,
        "pending": pending,
        "simulations": to_run,
        "state": state,
        "steps_per_point": config["periods"] * config["numerics"]["steps_per_period"],
        "seconds_per_point": per_point,
        "core_seconds": per_point * to_run,
        "core_seconds_cap": cap_per_point * to_run,
        "workers": workers,
        "parallel": min(workers, max(1, _parallel_chains(grid, to_run))),
        "wall_seconds": per_point * to_run / min(workers, max(1, _parallel_chains(grid, to_run))),
        "numerics": config["numerics"],
        "basis": basis,
        "protocol_periods": config["periods"],
        "window": config["window"],
        "fits": _fits(out, config, grid, decision.fits_pending if decision else grid.size, workers),
    }


def _refusal(out: Path, exc: SweepError) -> str:
    """The plan's ``state`` for a run that would refuse with ``exc``."""
    if isinstance(exc, ConfigMismatchError):
        return f"refused: {out} was made from a different config (differs in {', '.join(exc.differences)})"
    return "refused: " + "; ".join(line.strip() for line in str(exc).splitlines())


def _fits(out: Path, config: dict, grid: Grid, pending: int, workers: int) -> str:
    """ "" if the pending points fit the disk and memory, else the refusal's text (run_sweep raises it)."""
    try:
        check_fits(out, config, grid, pending, workers)
    except TooLargeError as exc:
        return str(exc)
    return ""


def describe_plan(plan: dict) -> str:
    """The dry-run report as text."""
    dims = " x ".join(f"{d} {k}" for d, k in plan["dims"].items())
    num = plan["numerics"]
    wall = format_duration(plan["wall_seconds"])
    lines = [
        f"sweep {plan['name']} -> {plan['out']}",
        f"  grid: {dims} = {plan['points']} points; {plan['pending']} pending ({plan['state']})",
        f"  each point: {plan['protocol_periods']} periods x {num['steps_per_period']} steps"
        f" at n = {num['n']} = {plan['steps_per_point']} steps; window {plan['window']} periods",
        f"  estimated cost: {plan['seconds_per_point']:.3g} s per point, {plan['simulations']} simulations,"
        f" {plan['core_seconds'] / 3600:.3g} core-hours; about {wall} on {plan['workers']} workers"
        + (
            f" (at most {plan['core_seconds_cap'] / 3600:.3g} core-hours if no point settles)"
            if plan["core_seconds_cap"] > plan["core_seconds"] * 1.001
            else ""
        ),
        f"  ({plan['basis']})",
    ]
    return "\n".join(lines)


def _parallel_chains(grid: Grid, to_run: int) -> int:
    return len(grid.chains) if len(grid.chains[0]) > 1 else to_run


def _chain_todo(chain: list[Point], status: np.ndarray | None, out: Path | None = None):
    """What to simulate of one chain: ``(todo, pending, carried)``.

    ``todo`` is the stretch of the chain to simulate, ``pending`` the indices in it to write, ``carried``
    the state the stretch starts from. A resumed continuation branch starts after its last finished point,
    from the ``restart_state`` stored with its last converged one; a cube without stored states re-runs
    the finished points before (deterministically, not re-written) to rebuild it.
    """
    pending = {p.index for p in chain if status is None or status[p.index] == PENDING}
    if not pending:
        return [], pending, None
    first = min(i for i, p in enumerate(chain) if p.index in pending)
    last = max(i for i, p in enumerate(chain) if p.index in pending)
    if first == 0 or len(chain) == 1:
        return chain[: last + 1], pending, None
    converged = [p for p in chain[:first] if status[p.index] == CONVERGED]
    if not converged:  # everything before failed: the branch starts afresh, as it did
        return chain[first : last + 1], pending, None
    text = read_restart_state(out, converged[-1].index) if out is not None else None
    if text is None:
        return chain[: last + 1], pending, None
    return chain[first : last + 1], pending, decode_state(text)


def _points_to_simulate(grid: Grid, status: np.ndarray | None, out: Path | None = None) -> int:
    if grid.single:  # counted, not iterated: a million-point plan stays metadata work
        return grid.size if status is None else int(np.count_nonzero(status == PENDING))
    return sum(len(_chain_todo(chain, status, out)[0]) for chain in grid.chains)


def _chains_to_run(grid: Grid, status: np.ndarray | None):
    """The chains that may have something to do: for a plain grid only the pending points' chains."""
    if grid.single and status is not None:
        for flat in np.flatnonzero(status.ravel() == PENDING):
            yield grid.chains[int(flat)]
    else:
        yield from grid.chains


def _failed_record(point: Point, message: str) -> dict:
    return {
        "index": point.index,
        "label": point.label(),
        "status": FAILED,
        "message": message,
        "values": {"message": message},
    }


def _run_synchronous(pf: PointFunction, grid: Grid, config: dict, status, writer) -> Iterator[dict]:
    for chain in _chains_to_run(grid, status):
        todo, pending, carried = _chain_todo(chain, status, writer.path)
        for point in todo:
            target = writer if point.index in pending else None
            if len(chain) == 1:
                record = run_single(pf, point, config, target)
            else:
                record, carried = run_link(pf, point, config, carried, target)
            if target is not None:
                yield record


def _run_threaded(
    pool: LocalThreads, pf: PointFunction, grid: Grid, config: dict, status, writer
) -> Iterator[dict]:
    """Each chain on one of the pool's threads, its points in order and from the same carried states as
    :func:`_run_synchronous` (so the same bits); the points are written here, in this thread, as they come
    back: the writes never overlap and stop with the run."""

    def chain_records(chain: list[Point]) -> Iterator[dict]:
        todo, pending, carried = _chain_todo(chain, status, writer.path)
        for point in todo:
            if len(chain) == 1:
                record = run_single(pf, point, config)
            else:
                record, carried = run_link(pf, point, config, carried)
            if point.index in pending:
                yield record

    for record in pool.imap(chain_records, _chains_to_run(grid, status)):
        yield writer.write_record(record)


def _run_distributed(client, pf: PointFunction, grid: Grid, config: dict, status, writer) -> Iterator[dict]:
    """Submit the chains, a bounded number of points at a time (memory must not grow with the grid); each
    worker writes its own points (chunk-aligned, never shared)."""
    from dask.distributed import as_completed

    futures = {}
    done = as_completed()
    limit = max(256, 8 * len(client.scheduler_info().get("workers", {}) or [1]))

    def drain(until: int):
        # A finished point's record is read back from the cube, where its worker wrote it, and never
        # fetched from that worker: a worker that dies holding the result (e.g. under the next point) makes
        # the scheduler recompute the finished point for the waiting client, and under load that fetch
        # was seen to hang for good. An erred point's exception (KilledWorker among them) is held by the
        # scheduler, not by a worker.
        while len(futures) > until:
            future = next(done)
            point = futures.pop(future)
            if future.status in ("error", "cancelled"):
                try:
                    exc = future.exception()
                    message = f"{type(exc).__name__}: {exc}"
                except Exception as error:  # noqa: BLE001 - cancelled, or the scheduler went away
                    message = f"{type(error).__name__}: {error}"
                result = writer.write_record(_failed_record(point, message))
            else:  # finished (and perhaps lost with its worker since: the cube has the record)
                result = writer.read_record(point.index, point.label())
                if result["status"] == PENDING:  # cannot happen unless the store lost the write
                    result = writer.write_record(
                        _failed_record(point, "the point finished but its record is not in the cube")
                    )
            future.release()
            yield result

    for chain in _chains_to_run(grid, status):
        todo, pending, carried = _chain_todo(chain, status, writer.path)
        for point in todo:
            target = writer if point.index in pending else None
            if len(chain) == 1:
                record = client.submit(run_single, pf, point, config, target, pure=False)
            else:
                link = client.submit(run_link, pf, point, config, carried, target, pure=False)
                record = client.submit(operator.itemgetter(0), link, pure=False)
                carried = client.submit(operator.itemgetter(1), link, pure=False)
            if target is not None:
                futures[record] = point
                done.add(record)
            else:
                record.release()
        yield from drain(limit)
    yield from drain(0)


def run_sweep(
    config: dict | str | os.PathLike,
    out: str | os.PathLike | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    overwrite: bool = False,
    strict: bool = False,
    progress: bool = True,
    *,
    retry_failed: bool = False,
    client=None,
    point_function: PointFunction | None = None,
    executor: Executor | None = None,
    summary: bool | None = None,
    progress_every: float = EVERY,
) -> Path:
    """Run (or resume) a sweep and return the path of its cube.

    Parameters
    ----------
    config
        A YAML path, or a config dict (validated and normalised here).
    out
        The cube's zarr directory; default ``results/cubes/<name>.zarr``.
    workers
        Worker processes of the local dask cluster (default: the machine's cores).
    scheduler
        Address of a running ``dask.distributed`` scheduler to use instead of a local cluster,
        ``"threads"`` to run the points on ``workers`` threads of this process (no cluster; the kernel
        releases the GIL), or ``"synchronous"`` to run every point in this process (debugging, tests).
    overwrite
        Replace an existing cube (of any config). A non-empty directory that is not a cube is never replaced.
    strict
        Raise :class:`FailedPointsError` at the end if any point failed.
    progress
        Draw the progress line and the final summary on stderr.
    summary
        Print the closing summary (counts, predicted beside measured cost, the first failures) on stderr;
        default: as ``progress``.
    progress_every
        Where stderr is not a terminal (a log file, CI), the progress line is printed as a new line at most
        every this many seconds (and at the end) instead of being redrawn; the workflow's cube jobs log one
        a minute. A positive number of seconds.
    retry_failed
        Run the cube's failed points again (e.g. after a solver fix or a lost worker), not only pending ones.
    client
        An existing ``dask.distributed.Client`` to run on (overrides ``workers`` and ``scheduler``); left
        open.
    point_function
        Test and benchmark hook replacing :func:`foilsweep.sweep.points.simulate_point` (see
        :mod:`foilsweep.sweep.standin`); must be picklable for dask.
    executor
        Where the points run, as one :class:`foilsweep.sweep.executor.Executor` (e.g. SLURM jobs:
        ``Executor(slurm=SlurmJobs(20, {"queue": "short"}))``); replaces ``workers``, ``scheduler`` and
        ``client``. Its client is started only when there are points to compute, after the lock, the
        resume decision and the size check, and stopped on every way out.

    Raises
    ------
    ConfigError
        If the config is invalid (nothing is written).
    SweepError
        If ``out`` holds a cube of a different config (and not ``overwrite``), or cannot be used; in
        particular :class:`CubeLockedError` if another run holds the cube's lock (see
        :mod:`foilsweep.sweep.lock`), :class:`TooLargeError` if the cube or the run would not fit the disk
        or memory (checked before any work), :class:`CubeDamagedError` if a resumed cube's coordinates or
        metadata are damaged (damaged points are recomputed, not raised).
    FailedPointsError
        With ``strict=True``, if points failed (the cube is complete and consolidated all the same).
    ValueError
        If ``progress_every`` is not a positive number (nothing is written).
    """
    if (
        isinstance(progress_every, bool)
        or not isinstance(progress_every, numbers.Real)
        or not (0 < progress_every < math.inf)
    ):
        raise ValueError(f"progress_every must be a positive number of seconds, got {progress_every!r}")
    config = _as_config(config)
    grid = expand_grid(config)
    executor = executor or Executor(workers=workers, scheduler=scheduler, client=client)
    options = RunOptions(
        overwrite,
        retry_failed,
        strict,
        progress,
        point_function,
        progress if summary is None else summary,
        float(progress_every),
    )
    out = Path(out) if out is not None else default_out(config)
    with CubeLock(out) as lock:
        if lock.taken_over and progress:
            gone = lock.taken_over
            print(
                f"foilsweep: took over the lock of a run that is gone (pid {gone.get('pid')} on "
                f"{gone.get('host')}, since {gone.get('started')})",
                file=sys.stderr,
            )
        return _run_locked(config, grid, out, executor, options)


@dataclass(frozen=True)
class RunOptions:
    """What a run does, apart from where it runs (:class:`~foilsweep.sweep.executor.Executor`); see
    :func:`run_sweep`."""

    overwrite: bool = False
    retry_failed: bool = False
    strict: bool = False
    progress: bool = True
    point_function: PointFunction | None = None
    summary: bool = True
    progress_every: float = EVERY


@dataclass
class _Tally:
    """The points this run wrote, for the summary: their measured cost against the prediction, failures."""

    predicted: PointCost
    measured: float = 0.0
    cpu: float = 0.0
    failures: list[dict] = field(default_factory=list)

    def add(self, record: dict) -> None:
        self.measured += float(record.get("seconds", 0.0))
        self.cpu += float(record.get("cpu_seconds", 0.0))
        if record["status"] == FAILED:
            self.failures.append(record)


def _run_locked(config: dict, grid: Grid, out: Path, executor: Executor, options: RunOptions) -> Path:
    """The run under the cube's lock: decide, check the size, start the executor only if there is work,
    prepare the cube, run the points, then record, consolidate and summarise."""
    decision = decide(out, config, grid, overwrite=options.overwrite, retry_failed=options.retry_failed)
    check_fits(out, config, decision.grid, decision.fits_pending, executor.cores)
    tally = _Tally(predicted=estimate_seconds(config, decision.grid, decision.status == PENDING))
    if decision.pending:
        _warm_up(config, executor, options)
    with executor.start() if decision.pending else contextlib.nullcontext() as client:
        repaired = prepare(decision, config, options.progress)
        if decision.pending:
            _run_points(client, decision, config, options, tally)
    if decision.action == RESUME and decision.pending:
        _record_resume(out, decision.pending, repaired)
    consolidate(out)
    return _summarise(out, config, decision.grid, tally, options)


def _warm_up(config: dict, executor: Executor, options: RunOptions) -> None:
    """Compile (or load) the kernels here, once, before any worker starts (several workers compiling the
    same numba cache at once can crash, numba #4807)."""
    if options.point_function is not None or executor.synchronous:
        return
    try:
        warm_up(config)
    except Exception as exc:  # noqa: BLE001 - nothing would run: say so, no traceback
        raise SweepError(f"cannot prepare the solver (numba warm-up): {type(exc).__name__}: {exc}") from exc


def _run_points(client, decision: Decision, config: dict, options: RunOptions, tally: _Tally) -> None:
    """Run the decision's pending points on ``client`` (None: in this process; a LocalThreads: on its threads,
    written here); each dask worker writes its own points into the cube, the records come back for the
    progress line and the tally."""
    grid, status = decision.grid, decision.status
    writer = CubeWriter(decision.out, config, grid)
    pf = options.point_function or simulate_point
    if client is None:
        records = _run_synchronous(pf, grid, config, status, writer)
    elif isinstance(client, LocalThreads):
        records = _run_threaded(client, pf, grid, config, status, writer)
    else:
        records = _run_distributed(client, pf, grid, config, status, writer)
    # Started once the cluster is up, so that the rate and ETA measure points, not start-up.
    failed = int(np.count_nonzero(status == FAILED))
    every = options.progress_every
    bar = Progress(grid.size, skipped=decision.finished, failed=failed, enabled=options.progress, every=every)
    try:
        for record in records:  # each point is already in the cube
            tally.add(record)
            bar.update(failed=record["status"] == FAILED)
    finally:
        bar.close()


def _record_resume(out: Path, points: int, repaired: int) -> None:
    """Add the resume to the cube's history attribute."""
    from ..metadata import VERSION as __version__

    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    history = read_attrs(out).get("history", "")
    update_attrs(
        out,
        history=f"{history}\n{now} resumed by foilsweep {__version__} ({points} points"
        + (f", {repaired} of them damaged and recomputed)" if repaired else ")"),
    )


def _summarise(out: Path, config: dict, grid: Grid, tally: _Tally, options: RunOptions) -> Path:
    """The closing lines on stderr (counts, cost, the first failures); with ``strict``, raise if any point
    of the cube failed."""
    status = read_status(out)
    failed = int(np.count_nonzero(status == FAILED))
    if options.summary:
        converged = int(np.count_nonzero(status == CONVERGED))
        print(
            f"sweep {config['name']}: {grid.size} points, {converged} converged, {failed} failed -> {out}",
            file=sys.stderr,
        )
        if tally.measured > 0:
            predicted = tally.predicted
            print(
                f"  cost: predicted {predicted['expected']:.0f} core-s (cap {predicted['cap']:.0f}), "
                f"measured {tally.measured:.0f} core-s (the points' wall times; {tally.cpu:.0f} CPU-s in "
                f"their threads), measured/predicted {tally.measured / max(predicted['expected'], 1e-9):.2f}",
                file=sys.stderr,
            )
        for record in tally.failures[:5]:
            print(f"  failed: {record['label']}: {record['message']}", file=sys.stderr)
        if len(tally.failures) > 5:
            print(f"  ... and {len(tally.failures) - 5} more (see the cube's `message`)", file=sys.stderr)
    if options.strict and failed:
        raise FailedPointsError(out, failed, grid.size)
    return out
