"""Running a sweep: prepare or resume the cube, fan the points out on dask, write each as it finishes."""

from __future__ import annotations

import datetime as _dt
import json
import operator
import os
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import CubeDamagedError, CubeLockedError, SweepError, TooLargeError
from .config import (
    Grid,
    Point,
    _jsonable,
    config_differences,
    config_fingerprint,
    expand_grid,
    load_config,
    normalize_config,
    reorder_grid,
)
from .cost import PointCost, estimate_counts
from .cube import (
    CONVERGED,
    FAILED,
    PENDING,
    CubeWriter,
    consolidate,
    is_cube,
    read_attrs,
    read_restart_state,
    read_status,
    update_attrs,
    write_template,
)
from .lock import CubeLock
from .points import PointFunction, decode_state, run_link, run_single, simulate_point, warm_up
from .progress import Progress, format_duration
from .size import check_fits
from .verify import reset_points, verify_cube

__all__ = [
    "CubeDamagedError",
    "CubeLockedError",
    "FailedPointsError",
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
) -> dict[str, Any]:
    """What a run would do, without doing it (``foilsweep sweep --dry-run``).

    Returns
    -------
    dict
        ``name, out, dims, shape, points, pending, state`` (new, resume, refused: ...),
        ``steps_per_point``, ``seconds_per_point`` (estimated), ``core_seconds``, ``workers``,
        ``wall_seconds`` (the estimate divided over the workers).
    """
    config = _as_config(config)
    grid = expand_grid(config)
    out = Path(out) if out is not None else default_out(config)
    pending = grid.size
    state = "new"
    if out.exists():
        if not is_cube(out):
            state = f"refused: {out} exists and is not a foilsweep cube"
        else:
            stored = json.loads(read_attrs(out).get("config", "{}"))
            diff = config_differences(stored, config)
            if diff:
                state = f"refused: {out} was made from a different config (differs in {', '.join(diff)})"
            else:
                pending = int(np.count_nonzero(read_status(out) == PENDING))
                state = f"resume: {grid.size - pending} of {grid.size} points already finished"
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
    to_run = _points_to_simulate(grid, read_status(out) if state.startswith("resume") else None, out)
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
        "wall_seconds": per_point * to_run / min(workers, max(1, _parallel_chains(grid, to_run))),
        "numerics": config["numerics"],
        "basis": basis,
        "protocol_periods": config["periods"],
        "window": config["window"],
        "fits": _fits(out, config, grid, pending, workers),
    }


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


def _prepare(out: Path, config: dict, grid: Grid, overwrite: bool) -> str:
    # Under the lock no one else writes a template of this cube: any left is from a killed run.
    for stale in out.parent.glob(f".{out.name}.template-*") if out.parent.is_dir() else ():
        shutil.rmtree(stale, ignore_errors=True)
    if out.exists() and not out.is_dir():
        raise SweepError(f"--out {out} exists and is not a directory")
    if out.exists() and not is_cube(out) and any(out.iterdir()):
        # Not even --overwrite deletes a directory that is not ours.
        raise SweepError(
            f"{out} exists and is not a foilsweep cube; refusing to touch it (pick another --out)"
        )
    if out.exists() and is_cube(out) and not overwrite:
        attrs = read_attrs(out)
        if attrs.get("config_fingerprint") != config_fingerprint(config):
            stored = json.loads(attrs.get("config", "{}"))
            diff = config_differences(stored, config) or ["(package defaults)"]
            raise SweepError(
                f"{out} was made from a different config (differs in: {', '.join(diff)}); "
                "use --overwrite to replace it, or --out for a new cube"
            )
        import zarr

        shape = tuple(zarr.open_array(str(out / "status"), mode="r").shape)  # metadata: works if damaged
        if shape != grid.shape:
            raise SweepError(f"{out} has shape {shape}, the config's grid {grid.shape}; use --overwrite")
        return "resume"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_template(out, config, grid)
    return "new"


def _client(workers: int | None, scheduler: str | None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    import dask

    n = workers or os.cpu_count() or 1
    # One point at a time per worker: a point that kills its worker then takes no queued neighbour with
    # it, and a point costs so much more than a scheduler round trip that nothing is lost.
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
    return Client(cluster), cluster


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


def _run_distributed(client, pf: PointFunction, grid: Grid, config: dict, status, writer) -> Iterator[dict]:
    """Submit the chains, a bounded number of points at a time (memory must not grow with the grid); each
    worker writes its own points (chunk-aligned, never shared)."""
    from dask.distributed import as_completed

    futures = {}
    done = as_completed()
    limit = max(256, 8 * len(client.scheduler_info().get("workers", {}) or [1]))

    def drain(until: int):
        while len(futures) > until:
            future = next(done)
            point = futures.pop(future)
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - e.g. a worker that died under the point
                result = writer.write_record(_failed_record(point, f"{type(exc).__name__}: {exc}"))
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
        Address of a running ``dask.distributed`` scheduler to use instead of a local cluster, or
        ``"synchronous"`` to run every point in this process (debugging, tests).
    overwrite
        Replace an existing cube (of any config). A non-empty directory that is not a cube is never replaced.
    strict
        Raise :class:`FailedPointsError` at the end if any point failed.
    progress
        Draw the progress line and the final summary on stderr.
    retry_failed
        Run the cube's failed points again (e.g. after a solver fix or a lost worker), not only pending ones.
    client
        An existing ``dask.distributed.Client`` to run on (overrides ``workers`` and ``scheduler``).
    point_function
        Test and benchmark hook replacing :func:`foilsweep.sweep.points.simulate_point` (see
        :mod:`foilsweep.sweep.standin`); must be picklable for dask.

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
    """
    config = _as_config(config)
    grid = expand_grid(config)
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise SweepError(f"workers must be a positive integer, got {workers!r}")
    out = Path(out) if out is not None else default_out(config)
    with CubeLock(out) as lock:
        if lock.taken_over and progress:
            gone = lock.taken_over
            print(
                f"foilsweep: took over the lock of a run that is gone (pid {gone.get('pid')} on "
                f"{gone.get('host')}, since {gone.get('started')})",
                file=sys.stderr,
            )
        return _run_locked(config, grid, out, workers, scheduler, overwrite, strict, progress, retry_failed,
                           client, point_function)  # fmt: skip


def _stored_coords(out: Path, grid: Grid) -> dict:
    import zarr

    group = zarr.open_group(str(out), mode="r", use_consolidated=False)
    return {d: np.asarray(group[d][...]) for d in grid.dims if d != "branch" and d in group}


def _repair(out: Path, progress: bool) -> int:
    """Verify a cube being resumed; reset its damaged points to pending. Returns how many were reset."""
    report = verify_cube(out)
    if report.unrepairable:
        raise CubeDamagedError(report.describe(limit=10))
    if report.points and progress:
        print(report.describe(limit=10).replace("resume (foilsweep sweep CONFIG --out CUBE) recomputes",
                                                "recomputing"), file=sys.stderr)  # fmt: skip
    return reset_points(out, report.points)


def _run_locked(config, grid, out, workers, scheduler, overwrite, strict, progress, retry_failed, client,
                point_function) -> Path:  # fmt: skip
    if not out.exists() or overwrite:
        check_fits(out, config, grid, grid.size, workers or os.cpu_count() or 1)
    mode = _prepare(out, config, grid, overwrite)
    # verify before reading the stored coordinates: a damaged coordinate is refused as damage (exit 3)
    repaired = _repair(out, progress) if mode == "resume" else 0
    if mode == "resume":
        grid = reorder_grid(grid, _stored_coords(out, grid), config.get("continuation"))
    status = read_status(out)
    if mode == "resume":
        check_fits(
            out, config, grid, int(np.count_nonzero(status == PENDING)), workers or os.cpu_count() or 1
        )
    if retry_failed:
        status = np.where(status == FAILED, PENDING, status).astype(status.dtype)
    finished = int(np.count_nonzero(status != PENDING))
    writer = CubeWriter(out, config, grid)
    pf = point_function or simulate_point
    new_failures: list[dict] = []
    measured = 0.0
    predicted = estimate_seconds(config, grid, status == PENDING)
    cluster = own_client = bar = None
    try:
        if finished < grid.size:
            if scheduler == "synchronous" and client is None:
                records = _run_synchronous(pf, grid, config, status, writer)
            else:
                if point_function is None:
                    try:
                        warm_up(config)
                    except Exception as exc:  # noqa: BLE001 - nothing would run: say so, no traceback
                        raise SweepError(
                            f"cannot prepare the solver (numba warm-up): {type(exc).__name__}: {exc}"
                        ) from exc
                if client is None:
                    own_client, cluster = _client(workers, scheduler)
                records = _run_distributed(client or own_client, pf, grid, config, status, writer)
            # Started once the cluster is up, so that the rate and ETA measure points, not start-up.
            bar = Progress(
                grid.size, skipped=finished, failed=int(np.count_nonzero(status == FAILED)), enabled=progress
            )
            for record in records:  # each point is already in the cube
                measured += float(record.get("seconds", 0.0))
                if record["status"] == FAILED:
                    new_failures.append(record)
                bar.update(failed=record["status"] == FAILED)
    finally:
        if bar is not None:
            bar.close()
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()
    if mode == "resume" and finished < grid.size:
        from foilsweep import __version__

        now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        history = read_attrs(out).get("history", "")
        update_attrs(
            out,
            history=f"{history}\n{now} resumed by foilsweep {__version__} ({grid.size - finished} points"
            + (f", {repaired} of them damaged and recomputed)" if repaired else ")"),
        )
    consolidate(out)
    status = read_status(out)
    failed = int(np.count_nonzero(status == FAILED))
    if progress:
        converged = int(np.count_nonzero(status == CONVERGED))
        print(
            f"sweep {config['name']}: {grid.size} points, {converged} converged, {failed} failed -> {out}",
            file=sys.stderr,
        )
        if measured > 0:
            print(
                f"  cost: predicted {predicted['expected']:.0f} core-s (cap {predicted['cap']:.0f}), "
                f"measured {measured:.0f} core-s (the points' wall times), measured/predicted "
                f"{measured / max(predicted['expected'], 1e-9):.2f}",
                file=sys.stderr,
            )
        for record in new_failures[:5]:
            print(f"  failed: {record['label']}: {record['message']}", file=sys.stderr)
        if len(new_failures) > 5:
            print(f"  ... and {len(new_failures) - 5} more (see the cube's `message`)", file=sys.stderr)
    if strict and failed:
        raise FailedPointsError(out, failed, grid.size)
    return out
