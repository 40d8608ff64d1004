"""Write the sweep cost table (src/foilsweep/sweep/cost_table.json) from finished cubes' measured point times.

Per point: its cost in seconds (``cpu_time``, the CPU time of the thread that ran it, where the cube has it:
honest on a busy machine; else ``wall_time``, which other processes inflate), the periods it ran and the cap
(``periods``). Binned by base, A and mu_t (nearest bin), at n = 64 (other n scaled by the model's n factor),
the table holds:

- ``cells``: per (base, A, mu_t) the median over converged points of that cost / (periods_run *
  steps_per_period): the cost of a step actually taken (the ``cap`` estimate);
- ``expected_cells``: per (base, settle or fixed_length, A, mu_t) the mean over every point, failed ones
  included, of the cost / (periods * steps_per_period): what a capped step costs in expectation, settled
  stops, early failures and slow whipping points averaged as they came (the ``expected`` estimate);
- ``settle_fraction``: per base, the fraction of capped periods that the settled cubes ran (the fallback);
- ``dynamics_factor``: per base, measured over expected for the cubes with ``dynamics`` (left out of the
  cells, whose points they would inflate with their twin runs).

Prints the table and, per cube, its measured cost (every point's, summed) beside two predictions: from
the table written (in sample) and from a table made without that cube (leave one out: what the model
would have said before the cube was run).

    python benchmarks/cost_table.py results/paper/cubes/*.zarr [--out src/foilsweep/sweep/cost_table.json]
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
A_BINS = [0.01, 0.03, 0.05, 0.1, 0.3, 0.5]
MU_T_BINS = [0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]


@dataclass
class Cube:
    name: str
    config: dict
    commit: str
    ok: np.ndarray  # converged
    clock: str  # the cube variable the times are from: cpu_time, or wall_time for older cubes
    timed: np.ndarray  # has a positive, finite time (converged or failed)
    A: np.ndarray
    mu_t: np.ndarray
    seconds: np.ndarray  # each point's cost, as measured (from ``clock``)
    per_run_step: np.ndarray  # at n = 64
    per_capped_step: np.ndarray  # at n = 64

    @property
    def measured(self) -> float:
        return float(np.sum(self.seconds[self.timed]))


def load(path: Path) -> Cube:
    import xarray as xr

    from foilsweep.sweep.cost import _n_factor

    cube = xr.open_zarr(path)
    config = json.loads(cube.attrs["config"])
    num = config["numerics"]
    clock = "cpu_time" if "cpu_time" in cube else "wall_time"
    flat = cube[["status", clock] + (["periods_run"] if "periods_run" in cube else [])]
    flat = flat.stack(point=list(cube["status"].dims)).load()
    ok = flat["status"].values == 1
    cap = float(config["periods"])
    run = flat["periods_run"].values if "periods_run" in flat else np.full(ok.shape, cap)
    seconds = flat[clock].values.astype(float)
    timed = np.isfinite(seconds) & (seconds > 0)
    scale = num["steps_per_period"] * _n_factor(num["n"])
    with np.errstate(invalid="ignore", divide="ignore"):
        per_run = seconds / (run * scale)
    return Cube(
        name=path.name,
        config=config,
        commit=cube.attrs.get("foilsweep_commit", "unknown"),
        clock=clock,
        ok=ok,
        timed=timed,
        A=np.broadcast_to(flat["A"].values, ok.shape).astype(float),
        mu_t=np.broadcast_to(flat["mu_t"].values, ok.shape).astype(float),
        seconds=seconds,
        per_run_step=per_run,
        per_capped_step=seconds / (cap * scale),
    )


def nearest(values, bins, log=False):
    v = np.log10(np.maximum(values, 1e-3)) if log else np.asarray(values, dtype=float)
    b = np.log10(bins) if log else np.asarray(bins, dtype=float)
    return np.argmin(np.abs(v[:, None] - b[None, :]), axis=1)


def _grid(A, mu, cost, reduce):
    i, j = nearest(A, A_BINS), nearest(mu, MU_T_BINS, log=True)
    table = [[None] * len(MU_T_BINS) for _ in A_BINS]
    count = [[0] * len(MU_T_BINS) for _ in A_BINS]
    for a in range(len(A_BINS)):
        for m in range(len(MU_T_BINS)):
            sel = (i == a) & (j == m)
            count[a][m] = int(sel.sum())
            if sel.any():
                table[a][m] = float(reduce(cost[sel]))
    return table, count


def _cat(parts, k):
    return np.concatenate([p[k] for p in parts]) if parts else np.array([])


def build(cubes: list[Cube]) -> dict:
    """The table from these cubes (see the module docstring)."""
    from foilsweep.sweep import cost

    run_parts: dict[str, list] = {}
    capped_parts: dict[str, list] = {}
    settle_run: dict[str, list[float]] = {}
    for c in cubes:
        if c.config.get("dynamics") is not None:
            continue
        base = c.config["base"]
        good = c.ok & np.isfinite(c.per_run_step) & (c.per_run_step > 0)
        run_parts.setdefault(base, []).append((c.A[good], c.mu_t[good], c.per_run_step[good]))
        key = f"{base}/{cost.sweep_kind(c.config)}"
        capped_parts.setdefault(key, []).append((c.A[c.timed], c.mu_t[c.timed], c.per_capped_step[c.timed]))
        if c.config.get("settle") is not None:
            ran = c.per_capped_step[c.ok] / c.per_run_step[c.ok]  # periods_run / cap
            acc = settle_run.setdefault(base, [0.0, 0.0])
            acc[0] += float(np.nansum(ran))
            acc[1] += float(np.sum(c.ok))
    cells, counts, expected, expected_counts = {}, {}, {}, {}
    for base, parts in run_parts.items():
        cells[base], counts[base] = _grid(_cat(parts, 0), _cat(parts, 1), _cat(parts, 2), np.median)
    for key, parts in capped_parts.items():
        expected[key], expected_counts[key] = _grid(_cat(parts, 0), _cat(parts, 1), _cat(parts, 2), np.mean)
    table = {
        "A_bins": A_BINS,
        "mu_t_bins": MU_T_BINS,
        "cells": cells,
        "points": counts,
        "expected_cells": expected,
        "expected_points": expected_counts,
        "settle_fraction": {b: (r / n if n else 1.0) for b, (r, n) in settle_run.items()},
    }
    factor: dict[str, list[float]] = {}
    for c in cubes:
        if c.config.get("dynamics") is None:
            continue
        plain = {k: v for k, v in c.config.items() if k != "dynamics"}
        predicted = predict(c, plain, table)
        acc = factor.setdefault(c.config["base"], [0.0, 0.0])
        acc[0] += c.measured
        acc[1] += predicted
    table["dynamics_factor"] = {b: m / p for b, (m, p) in factor.items() if p > 0}
    return table


def predict(c: Cube, config: dict, table: dict) -> float:
    from foilsweep.sweep import cost

    counts: dict[tuple[float, float], int] = {}
    for a, m in zip(c.A, c.mu_t, strict=True):
        counts[(float(a), float(m))] = counts.get((float(a), float(m)), 0) + 1
    return cost.estimate_counts(config, counts, table)["expected"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cubes", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=ROOT / "src" / "foilsweep" / "sweep" / "cost_table.json")
    parser.add_argument("--note", default="", help="e.g. how loaded the machine was")
    args = parser.parse_args(argv)

    cubes = [load(p) for p in args.cubes]
    table = build(cubes)
    total = sum(int(np.sum(c.timed)) for c in cubes)
    commits = sorted({c.commit for c in cubes})
    today = dt.date.today().isoformat()
    out = {
        "source": f"{total} points of {len(cubes)} cubes (commit {', '.join(commits)}), {today}"
        + (f"; {args.note}" if args.note else ""),
        **table,
    }
    args.out.write_text(json.dumps(out, indent=1) + "\n")

    from foilsweep.sweep import cost

    cost.cost_table.cache_clear()
    for label, key in (("median us per step taken", "cells"), ("mean us per capped step", "expected_cells")):
        for base, grid in table[key].items():
            print(f"\n{base}: {label} at n = 64 (rows A, columns mu_t)")
            print("A \\ mu_t " + " ".join(f"{m:>7g}" for m in MU_T_BINS))
            for a, row in zip(A_BINS, grid, strict=True):
                print(f"{a:<9g}" + " ".join(f"{v * 1e6:7.1f}" if v is not None else "      -" for v in row))
    print(f"\nsettle fraction of the cap: {table['settle_fraction']}")
    print(f"dynamics factor: {table['dynamics_factor']}")
    print(
        "\ncube                     in sample   leave one out   measured (core-s)   ratio (leave one out)"
        "   from"
    )
    sums = [0.0, 0.0, 0.0]
    for c in cubes:
        inside = predict(c, c.config, table)
        rest = [d for d in cubes if d is not c]
        outside = predict(c, c.config, build(rest)) if rest else float("nan")
        sums = [sums[0] + inside, sums[1] + outside, sums[2] + c.measured]
        ratio = outside / c.measured if c.measured else float("nan")
        print(f"{c.name:24s} {inside:10.0f} {outside:15.0f} {c.measured:19.0f} {ratio:21.2f}   {c.clock}")
    print(f"{'all':24s} {sums[0]:10.0f} {sums[1]:15.0f} {sums[2]:19.0f} {sums[1] / sums[2]:21.2f}")
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
