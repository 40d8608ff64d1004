"""Write the sweep cost table (src/foilsweep/sweep/cost_table.json) from finished cubes' measured point times.

Each converged point: wall time / (periods_run * steps_per_period), scaled to n = 64, binned by base, A and
mu_t (nearest bin); the table holds the median per cell, the points per cell and, per base, the fraction of
the capped periods that the cubes run with ``settle`` actually simulated. Prints the table and, per cube,
the cost the new table predicts beside the cube's measured total.

    python benchmarks/cost_table.py results/paper/cubes/*.zarr [--out src/foilsweep/sweep/cost_table.json]
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
A_BINS = [0.01, 0.03, 0.05, 0.1, 0.3, 0.5]
MU_T_BINS = [0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]


def points(path: Path):
    import xarray as xr

    from foilsweep.sweep.cost import _n_factor

    cube = xr.open_zarr(path)
    config = json.loads(cube.attrs["config"])
    num = config["numerics"]
    flat = cube[["status", "wall_time"] + (["periods_run"] if "periods_run" in cube else [])]
    flat = flat.stack(point=list(cube["status"].dims)).load()
    ok = flat["status"].values == 1
    run = flat["periods_run"].values if "periods_run" in flat else np.full(ok.shape, float(config["periods"]))
    A = np.broadcast_to(flat["A"].values, ok.shape)
    mu_t = np.broadcast_to(flat["mu_t"].values, ok.shape)
    per_step = flat["wall_time"].values / (run * num["steps_per_period"]) / _n_factor(num["n"])
    return config, ok, A, mu_t, per_step, run


def nearest(values, bins, log=False):
    v = np.log10(np.maximum(values, 1e-3)) if log else np.asarray(values, dtype=float)
    b = np.log10(bins) if log else np.asarray(bins, dtype=float)
    return np.argmin(np.abs(v[:, None] - b[None, :]), axis=1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cubes", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=ROOT / "src" / "foilsweep" / "sweep" / "cost_table.json")
    parser.add_argument("--note", default="", help="e.g. how loaded the machine was")
    args = parser.parse_args(argv)

    samples = {"fixed": [], "free": []}
    settle_run = {"fixed": [0.0, 0.0], "free": [0.0, 0.0]}
    commits = set()
    cubes = []
    for path in args.cubes:
        import xarray as xr

        config, ok, A, mu_t, per_step, run = points(path)
        commits.add(xr.open_zarr(path).attrs.get("foilsweep_commit", "unknown"))
        base = config["base"]
        good = ok & np.isfinite(per_step) & (per_step > 0)
        samples[base].append((A[good], mu_t[good], per_step[good]))
        if config.get("settle") is not None:
            settle_run[base][0] += float(np.sum(run[ok]))
            settle_run[base][1] += float(np.sum(ok)) * config["periods"]
        cubes.append((path, config, ok, A, mu_t, per_step, run))

    cells, counts = {}, {}
    for base, parts in samples.items():
        if not parts:
            continue
        A = np.concatenate([p[0] for p in parts])
        mu = np.concatenate([p[1] for p in parts])
        cost = np.concatenate([p[2] for p in parts])
        i, j = nearest(A, A_BINS), nearest(mu, MU_T_BINS, log=True)
        table = [[None] * len(MU_T_BINS) for _ in A_BINS]
        count = [[0] * len(MU_T_BINS) for _ in A_BINS]
        for a in range(len(A_BINS)):
            for m in range(len(MU_T_BINS)):
                sel = (i == a) & (j == m)
                count[a][m] = int(sel.sum())
                if sel.any():
                    table[a][m] = float(np.median(cost[sel]))
        cells[base], counts[base] = table, count
    total = sum(sum(sum(r) for r in c) for c in counts.values())
    today = dt.date.today().isoformat()
    out = {
        "source": f"{total} points of {len(args.cubes)} cubes (commit {', '.join(sorted(commits))}), {today}"
        + (f"; {args.note}" if args.note else ""),
        "A_bins": A_BINS,
        "mu_t_bins": MU_T_BINS,
        "cells": cells,
        "points": counts,
        "settle_fraction": {b: (r / c if c else 1.0) for b, (r, c) in settle_run.items()},
    }
    args.out.write_text(json.dumps(out, indent=1) + "\n")

    from foilsweep.sweep import cost

    cost.cost_table.cache_clear()
    for base, table in cells.items():
        print(f"\n{base}: median us per step at n = 64 (rows A, columns mu_t)")
        print("A \\ mu_t " + " ".join(f"{m:>7g}" for m in MU_T_BINS))
        for a, row in zip(A_BINS, table, strict=True):
            print(f"{a:<9g}" + " ".join(f"{v * 1e6:7.1f}" if v is not None else "      -" for v in row))
    print(f"\nsettle fraction of the cap: {out['settle_fraction']}")
    print("\ncube                     predicted cap   expected   measured (core-s)")
    for path, config, ok, A, mu_t, per_step, run in cubes:
        params = [{"A": float(a), "mu_t": float(m)} for a, m in zip(A[ok], mu_t[ok], strict=True)]
        estimate = cost.estimate_points(config, params)
        measured = float(np.nansum(per_step[ok] * run[ok] * config["numerics"]["steps_per_period"]))
        measured *= cost._n_factor(config["numerics"]["n"])
        print(f"{path.name:24s} {estimate['cap']:12.0f} {estimate['expected']:10.0f} {measured:10.0f}")
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
