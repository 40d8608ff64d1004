"""Sweep throughput: points per second and parallel efficiency on 1 and 2 dask workers, per-point overhead.

Points take about one second each (``--seconds``). By default they are real solver points (simulate +
reduction, the period count calibrated to the target time); ``--standin`` uses CPU-bound stand-in points of
exactly that cost instead. Printed:

- the serial cost of one point measured in this process (no dask, no zarr);
- per worker count: wall time of ``run_sweep`` on an already running LocalCluster, points per second,
  parallel efficiency = (points x serial cost) / (workers x wall time), the share of worker time spent
  inside points (their own ``wall_time`` in the cube, so measured under the same load), and the rate
  relative to the 1-worker rate;
- the per-point overhead (scheduling, transfer, the worker's zarr region write) as a fraction of the
  point's cost: the marginal time per point between a sweep of N and one of 2N points on 1 worker, so the
  per-sweep set-up (template, consolidation) is left out and printed apart; and the zarr write alone.

Every timing is the best of several (``--repeat``), and the load average is printed before and after: on a
shared machine the other processes' load, not the sweep machinery, decides the figures, so compare them only
on a quiet one.

Usage: ``python benchmarks/sweep.py [--seconds 1.0] [--points-per-worker 8] [--repeat 2] [--standin]``.
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from foilsweep.sweep import expand_grid, normalize_config, open_cube, run_sweep
from foilsweep.sweep.cube import CubeWriter, write_template
from foilsweep.sweep.points import simulate_point, warm_up
from foilsweep.sweep.standin import synthetic_point

BASE = {
    "name": "benchmark",
    "base": "fixed",
    "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]},
    "periods": 10,
    "window": 5,
    "numerics": {"n": 64, "steps_per_period": 400},
    "store": {"shapes": True, "tip": True, "spectrum": True},
}


def time_writes(point_function, periods: int, directory: Path, points: int = 8) -> float:
    """Seconds of one point's zarr region write (data, then status), measured in this process."""
    config = config_for(points, periods)
    grid = expand_grid(config)
    write_template(directory / "writes.zarr", config, grid)
    writer = CubeWriter(directory / "writes.zarr", config, grid)
    values, _ = point_function(grid.points[0].parameters, config, None)
    values = {**values, "message": "", "wall_time": 1.0, "cpu_time": 1.0}
    times = []
    for point in grid.points:
        start = time.perf_counter()
        writer.write(point.index, 1, values)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def config_for(points: int, periods: int) -> dict:
    # Nearly equal points (B differs by 1e-4 between them) so that every point costs the same.
    config = dict(BASE, periods=periods, window=max(1, min(5, periods // 2)))
    config["grid"] = {"A": [0.1], "B": [1.0 + 1e-4 * k for k in range(points)], "mu_t": [1.0]}
    return normalize_config(config)


def time_serial(point_function, config: dict, repeats: int) -> float:
    parameters = {"A": 0.1, "B": 1.0, "mu_t": 1.0, "mu_f": 1.0}
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        point_function(parameters, config, None)
        times.append(time.perf_counter() - start)
    return min(times)


def calibrate(seconds: float) -> int:
    """Periods per point for real solver points of about ``seconds`` (two rounds of measure and rescale)."""
    periods = 8
    for _ in range(2):
        cost = time_serial(simulate_point, config_for(1, periods), 2)
        periods = max(2, round(periods * seconds / cost))
    return periods


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="target cost of one point")
    parser.add_argument(
        "--points-per-worker", type=int, default=6, help="the small sweep; the large has twice"
    )
    parser.add_argument("--repeat", type=int, default=2, help="runs per worker count; the best is kept")
    parser.add_argument(
        "--standin",
        choices=["busy", "sleep"],
        help="stand-in points instead of the solver: CPU-bound (busy) or sleeping (sleep, which "
        "isolates the machinery's overhead from CPU contention on a shared machine)",
    )
    args = parser.parse_args()

    print(f"cores: {os.cpu_count()}, load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.standin:
        busy = args.standin == "busy"
        point_function = functools.partial(synthetic_point, seconds=args.seconds, busy=busy)
        periods, kind = 10, f"stand-in points ({args.standin} {args.seconds} s)"
    else:
        warm_up(BASE)
        point_function = simulate_point
        periods = calibrate(args.seconds)
        kind = f"solver points (n = 64, 400 steps/period, {periods} periods)"
    serial = time_serial(point_function, config_for(1, periods), 3)
    print(f"{kind}: serial cost {serial:.3f} s per point (best of 3, no dask, no zarr)")

    hook = point_function if args.standin else None
    # walls[w][m]: best wall time of a sweep of m * points_per_worker * w points on w workers (m = 1, 2);
    # busy[w][m]: the points' own time in that run (their wall_time in the cube, measured in the workers).
    walls: dict[int, dict[int, float]] = {1: {}, 2: {}}
    busy: dict[int, dict[int, float]] = {1: {}, 2: {}}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
            )
            with Client(cluster) as client:
                # one throw-away sweep so that every worker has imported and loaded the numba cache
                run_sweep(
                    config_for(workers, 2),
                    out=Path(tmp) / f"warm{workers}.zarr",
                    client=client,
                    progress=False,
                    point_function=hook,
                )
                for k in range(args.repeat):
                    for m in (1, 2):
                        points = m * args.points_per_worker * workers
                        start = time.perf_counter()
                        out = run_sweep(
                            config_for(points, periods),
                            out=Path(tmp) / f"b{workers}-{m}-{k}.zarr",
                            client=client,
                            progress=False,
                            point_function=hook,
                        )
                        wall = time.perf_counter() - start
                        if wall < walls[workers].get(m, float("inf")):
                            walls[workers][m] = wall
                            busy[workers][m] = float(open_cube(out).wall_time.sum())
            cluster.close()
        write = time_writes(point_function, periods, Path(tmp))
    # the machine may be shared: a second serial measurement, and the best of both
    serial = min(serial, time_serial(point_function, config_for(1, periods), 3))
    print(f"serial cost after the runs, best of all: {serial:.3f} s per point")
    rates = {}
    for workers in (1, 2):
        n = args.points_per_worker * workers
        wall, own = walls[workers][2], busy[workers][2]
        rates[workers] = 2 * n / wall
        # the marginal cost of n more points, free of the per-sweep set-up (template, consolidation)
        marginal = (walls[workers][2] - walls[workers][1]) / n
        setup = 2 * walls[workers][1] - walls[workers][2]
        line = (
            f"{workers} worker(s): {2 * n} points in {wall:.2f} s = {rates[workers]:.3f} pt/s;"
            f" parallel efficiency {100 * 2 * n * serial / (workers * wall):.1f} % against the serial cost,"
            f" {100 * own / (workers * wall):.1f} % of worker time inside points;"
            f" marginal {marginal:.3f} s per point, per-sweep set-up {setup:.2f} s"
        )
        if workers > 1:
            line += f"; {100 * rates[workers] / (workers * rates[1]):.1f} % of {workers} x the 1-worker rate"
        print(line)
    n1 = args.points_per_worker
    marginal_overhead = (walls[1][2] - walls[1][1]) / n1 / serial - 1
    own_per_point = busy[1][2] / (2 * n1)
    print(
        f"per-point overhead (scheduling + transfer + zarr write), 1 worker, marginal: "
        f"{100 * marginal_overhead:.1f} % of the serial cost"
        f" ({100 * ((walls[1][2] - walls[1][1]) / n1 / own_per_point - 1):.1f} % of the points' own time in"
        f" the run); the zarr region write alone {1000 * write:.1f} ms = {100 * write / serial:.1f} %"
    )
    print(f"load average at the end: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
