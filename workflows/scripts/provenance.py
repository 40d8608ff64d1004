"""Write the run's provenance (results/<root>/provenance.json): what made every committed figure.

Usage: provenance.py --profile NAME --cores N --configs CFG ... --cubes CUBE ... --benchmarks TSV ... --out F

Package version and git commit of this run and of each cube (a cube keeps the commit it was created by;
a resumed cube its creator's), each effective sweep config with its sha256, the cores, the cube jobs'
wall times, core-hours (the points' own wall times summed) and per sweep the points converged / failed /
pending and, where the criterion judged them, settled / not settled with the periods actually run.
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import math
import platform
from pathlib import Path

import numpy as np
from report import _job_seconds  # the snakemake benchmark reader (this directory is on sys.path)


def snakemake_invocations(log_dir: Path) -> list[dict]:
    """Start and end of every snakemake run in this working directory (`.snakemake/log/<start>.snakemake.log`,
    the file's last change being the run's end): the elapsed time of a workflow run that was interrupted and
    resumed is their sum. A run that printed nothing but its start (an --unlock) is left out."""
    out = []
    for path in sorted(log_dir.glob("*.snakemake.log")):
        try:
            start = dt.datetime.strptime(path.name.split(".snakemake.log")[0], "%Y-%m-%dT%H%M%S.%f")
        except ValueError:
            continue
        start = start.replace(tzinfo=dt.timezone.utc)
        end = dt.datetime.fromtimestamp(path.stat().st_mtime, tz=dt.timezone.utc)
        if path.stat().st_size < 500:
            continue
        out.append(
            {
                "start": start.strftime("%Y-%m-%dT%H:%M:%SZ"),
                "end": end.strftime("%Y-%m-%dT%H:%M:%SZ"),
                "seconds": max(0.0, (end - start).total_seconds()),
            }
        )
    return out


def sweep_record(cube_path: str, config_path: str, benchmark: str | None) -> dict:
    import xarray as xr

    from foilsweep.analysis.cubes import settled_summary, status_counts, under_resolved

    cube = xr.open_zarr(cube_path, chunks=None)  # read whole: a dask graph costs more than the reads
    counts = status_counts(cube)
    record = {
        "cube": Path(cube_path).name,
        "config": config_path,
        "config_sha256": hashlib.sha256(Path(config_path).read_bytes()).hexdigest(),
        "config_fingerprint": cube.attrs.get("config_fingerprint", ""),
        "foilsweep_version": cube.attrs.get("foilsweep_version", ""),
        "foilsweep_commit": cube.attrs.get("foilsweep_commit", "not recorded (cube older than the attr)"),
        "created": cube.attrs.get("history", ""),
        "protocol": cube.attrs.get("protocol", ""),
        "numerics": json.loads(cube.attrs.get("numerics", "{}")),
        "points": int(cube["status"].size),
        "converged": counts["converged"],
        "failed": counts["failed"],
        "pending": counts["pending"],
        "simulation_core_seconds": float(np.nansum(cube["wall_time"].values)),
        "job_wall_seconds": _job_seconds([benchmark]).get(Path(benchmark).stem, (math.nan,))[0]
        if benchmark
        else math.nan,
    }
    settled = settled_summary(cube)
    if settled is not None:
        for key in ("settled", "not_settled", "periods_run", "periods_cap"):
            record[key] = settled[key]
    coarse = under_resolved(cube)
    if coarse is not None:  # converged points above UNDER_RESOLVED_TURNING (cubes made before it lack it)
        record["under_resolved"] = int(coarse.values.sum())
    return record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", required=True)
    parser.add_argument("--cores", type=int, required=True, help="the run's --cores; 0 on a cluster executor")
    parser.add_argument("--configs", nargs="+", required=True)
    parser.add_argument("--cubes", nargs="+", required=True)
    parser.add_argument("--benchmarks", nargs="*", default=[])
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    if len(args.configs) != len(args.cubes):
        parser.error("--configs and --cubes must name the same sweeps in the same order")

    import foilsweep
    from foilsweep.sweep.cube import source_commit

    bench = {Path(b).stem: b for b in args.benchmarks}
    sweeps = {}
    for config, cube in zip(args.configs, args.cubes, strict=True):
        name = Path(cube).name.removesuffix(".zarr")
        sweeps[name] = sweep_record(cube, config, bench.get(name))
    walls = [s["job_wall_seconds"] for s in sweeps.values() if math.isfinite(s["job_wall_seconds"])]
    runs = snakemake_invocations(Path(".snakemake") / "log")
    core_seconds = sum(s["simulation_core_seconds"] for s in sweeps.values())
    out = {
        "profile": args.profile,
        "written": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "foilsweep_version": foilsweep.__version__,
        "git_commit": source_commit(),
        "commits_of_cubes": sorted({s["foilsweep_commit"] for s in sweeps.values()}),
        "cores": args.cores or None,  # null: the jobs ran on a cluster executor, which has no core total
        "machine": f"{platform.machine()}, {platform.system()} {platform.release()}, "
        f"Python {platform.python_version()}",
        "wall_seconds": sum(r["seconds"] for r in runs) if runs else sum(walls),
        "wall_seconds_comment": "elapsed time of the snakemake runs in this working directory summed (an "
        "interrupted and resumed workflow is several runs; see snakemake_runs); without logs, the cube "
        "jobs' last wall times summed",
        "snakemake_runs": runs,
        "cube_job_wall_seconds": sum(walls),
        "core_hours": core_seconds / 3600.0,
        "core_hours_comment": "the points' own wall times summed (one core each)",
        "points": sum(s["points"] for s in sweeps.values()),
        "failed": sum(s["failed"] for s in sweeps.values()),
        "sweeps": sweeps,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1, sort_keys=False) + "\n")
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
