"""Per-job start-up of the workflow, before/after side by side in one run (issue 8: the quick profile's wall
time is more than half start-up).

Every figure is measured in fresh processes, the two executors alternating, and the median of ``--repeat``
runs is printed (each row's spread too), with the load average before and after: on a shared machine the
other processes decide the absolute numbers, so compare the columns of one run, not runs.

The cube job's stages, each in the job's own order:

- ``python -c pass``: the interpreter;
- imports: what ``python -m foilsweep.cli sweep`` imports before it can plan (foilsweep, xarray, zarr, dask,
  the numba kernel's modules);
- numba cache load: the sweep's warm-up (``foilsweep.sweep.points.warm_up``) in a fresh process, fixed and
  free base;
- executor start until both workers can compute: *before* a ``LocalCluster`` of two worker processes (the
  default of ``foilsweep sweep --workers 2`` and, before issue 8, of every workflow sweep job), each worker
  importing foilsweep and loading the numba cache for its first point; *after* ``--scheduler threads``
  (two threads of the job's process, already warm);
- executor stop;
- the cube's zarr template, one point's write and the consolidation;
- a whole tiny cube job, ``python -m foilsweep.cli sweep`` on a two-point sweep of negligible cost (n = 16,
  one period), from the shell: the per-job overhead as the workflow pays it.

And the other jobs: a figure or fit job's imports (``import foilsweep; from foilsweep import figures``), and
snakemake's own cost per job (a throw-away Snakefile of trivial shell jobs at ``--cores 2``).

Usage: ``python benchmarks/startup.py [--repeat 3] [--no-snakemake]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

PYTHON = sys.executable
TINY = {
    "name": "startup",
    "base": "fixed",
    "grid": {"A": [0.1], "B": [0.5, 2.0], "mu_t": [1.0]},
    "periods": 1,
    "window": 1,
    "numerics": {"n": 16, "steps_per_period": 100},
}

# Run in a fresh process; prints one JSON object of seconds.
IMPORTS = """
import json, time
t = time.perf_counter()
import foilsweep.cli, foilsweep.sweep, foilsweep.sweep.run  # what `foilsweep sweep` imports to plan
print(json.dumps({"imports": time.perf_counter() - t}))
"""

WARM_UP = """
import json, time
from foilsweep.sweep import normalize_config
from foilsweep.sweep.points import warm_up
base = {"name": "w", "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]}, "periods": 2}
t = time.perf_counter()
warm_up(normalize_config({**base, "base": "fixed"}))
warm_up(normalize_config({**base, "base": "free"}))
print(json.dumps({"numba": time.perf_counter() - t}))
"""

EXECUTOR = """
import json, sys, time
from foilsweep.sweep import normalize_config
from foilsweep.sweep.executor import Executor, LocalThreads
from foilsweep.sweep.points import warm_up
config = normalize_config({"name": "w", "base": "fixed", "grid": {"A": [0.1], "B": [1.0], "mu_t": [1.0]},
                           "periods": 2})
warm_up(config)  # the job's own warm-up, before any worker starts (as run_sweep does)
kind = sys.argv[1]
executor = Executor(workers=2, scheduler="threads" if kind == "threads" else None)
t0 = time.perf_counter()
context = executor.start()
client = context.__enter__()
t1 = time.perf_counter()
if isinstance(client, LocalThreads):
    list(client.imap(lambda i: [warm_up(config)], range(2)))
else:
    # one first task per worker: it imports foilsweep and loads the numba cache there
    workers = list(client.scheduler_info()["workers"])
    client.gather([client.submit(warm_up, config, workers=[w], pure=False) for w in workers])
t2 = time.perf_counter()
context.__exit__(None, None, None)
t3 = time.perf_counter()
print(json.dumps({"start": t1 - t0, "ready": t2 - t1, "stop": t3 - t2}))
"""

ZARR = """
import json, sys, tempfile, time
from pathlib import Path
from foilsweep.sweep import expand_grid, normalize_config
from foilsweep.sweep.cube import CubeWriter, consolidate, write_template
from foilsweep.sweep.points import run_single, simulate_point
config = normalize_config(json.loads(sys.argv[1]))
grid = expand_grid(config)
record = run_single(simulate_point, grid.points[0], config)
with tempfile.TemporaryDirectory() as tmp:
    out = Path(tmp) / "c.zarr"
    t0 = time.perf_counter()
    write_template(out, config, grid)
    t1 = time.perf_counter()
    CubeWriter(out, config, grid).write_record(record)
    t2 = time.perf_counter()
    consolidate(out)
    t3 = time.perf_counter()
print(json.dumps({"template": t1 - t0, "write": t2 - t1, "consolidate": t3 - t2}))
"""

FIGURE_IMPORTS = """
import json, time
t = time.perf_counter()
import foilsweep
from foilsweep import figures
print(json.dumps({"figure_imports": time.perf_counter() - t}))
"""


def python_json(code: str, *args: str) -> dict:
    out = subprocess.run([PYTHON, "-c", code, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def wall(command: list[str], **kwargs) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kwargs)
    return time.perf_counter() - start


def cube_job(config_path: Path, out: Path, kind: str) -> float:
    """Wall seconds of one whole `foilsweep sweep` job on a fresh cube, as the cube rule runs it."""
    shutil.rmtree(out, ignore_errors=True)
    execution = ["--scheduler", "threads", "--workers", "2"] if kind == "threads" else ["--workers", "2"]
    command = [PYTHON, "-m", "foilsweep.cli", "sweep", str(config_path), "--out", str(out), *execution]
    return wall([*command, "--no-progress", "--summary"])


def snakemake_per_job(directory: Path, jobs: int = 20) -> tuple[float, float]:
    """(seconds of a snakemake run of one trivial job, extra seconds per further trivial job)."""
    snakemake = Path(PYTHON).with_name("snakemake")
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "Snakefile").write_text(
        textwrap.dedent(
            """
            N = int(config.get("jobs", 1))
            rule all:
                input: expand("out/{i}.txt", i=range(N))
            rule one:
                output: "out/{i}.txt"
                shell: "touch {output}"
            """
        )
    )

    def run(n: int) -> float:
        shutil.rmtree(directory / "out", ignore_errors=True)
        shutil.rmtree(directory / ".snakemake", ignore_errors=True)
        return wall([str(snakemake), "--cores", "2", "--quiet", "--config", f"jobs={n}"], cwd=directory)

    one, many = run(1), run(jobs + 1)
    return one, (many - one) / jobs


def summary(values: list[float]) -> str:
    if not values:
        return "-"
    med = statistics.median(values)
    spread = f" ({min(values):.2f}-{max(values):.2f})" if len(values) > 1 else ""
    return f"{med:6.2f} s{spread}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="fresh-process runs of each figure (median)")
    parser.add_argument("--no-snakemake", action="store_true", help="skip snakemake's per-job cost")
    args = parser.parse_args(argv)
    import yaml

    import foilsweep

    print(f"foilsweep {foilsweep.__version__} from {Path(foilsweep.__file__).parent}; {os.cpu_count()} cores")
    load_before = os.getloadavg()
    print(f"load average before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
    rows: dict[str, dict[str, list[float]]] = {}

    def add(stage: str, kind: str, value: float) -> None:
        rows.setdefault(stage, {"before": [], "after": []})[kind].append(value)

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        config_path = tmp / "startup.yaml"
        config_path.write_text(yaml.safe_dump(TINY))
        python_json(WARM_UP)  # the numba cache exists before anything is timed
        for r in range(args.repeat):
            both = ("processes", "threads") if r % 2 == 0 else ("threads", "processes")
            interpreter = wall([PYTHON, "-c", "pass"])
            imports = python_json(IMPORTS)["imports"]
            numba = python_json(WARM_UP)["numba"]
            zarr_times = python_json(ZARR, json.dumps(TINY))
            for kind in ("before", "after"):  # the same in both: the job's process is unchanged
                add("python -c pass", kind, interpreter)
                add("imports of a cube job", kind, imports)
                add("numba cache load (warm-up, both bases)", kind, numba)
                add("zarr template + 1 point + consolidate", kind, sum(zarr_times.values()))
            for kind in both:
                label = "before" if kind == "processes" else "after"
                times = python_json(EXECUTOR, kind)
                add("executor start", label, times["start"])
                add("  ... until both workers computed (import, numba)", label, times["ready"])
                add("executor stop", label, times["stop"])
                add(
                    "whole tiny cube job (2 points, from the shell)",
                    label,
                    cube_job(config_path, tmp / "c.zarr", kind),
                )
            figure = python_json(FIGURE_IMPORTS)["figure_imports"]
            add("figure/fit job imports (import foilsweep, figures)", "before", figure)
            add("figure/fit job imports (import foilsweep, figures)", "after", figure)
        snake = None
        if not args.no_snakemake:
            snake = snakemake_per_job(tmp / "snake")
    load_after = os.getloadavg()

    width = max(len(k) for k in rows) + 2
    print(f"\n{'stage':{width}s} {'before (2 worker processes)':>28s} {'after (2 threads)':>28s}")
    for stage, values in rows.items():
        print(f"{stage:{width}s} {summary(values['before']):>28s} {summary(values['after']):>28s}")
    ex = ("executor start", "  ... until both workers computed (import, numba)", "executor stop")
    before = sum(statistics.median(rows[k]["before"]) for k in ex)
    after = sum(statistics.median(rows[k]["after"]) for k in ex)
    print(f"{'executor total (start, ready, stop)':{width}s} {before:6.2f} s{'':>20s} {after:6.2f} s")
    if snake is not None:
        print(
            f"\nsnakemake: a run of one trivial shell job {snake[0]:.2f} s, {snake[1]:.3f} s per further job"
        )
    print(f"load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
