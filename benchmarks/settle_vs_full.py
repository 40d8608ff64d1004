"""Settled stop against full length, every point of whole cubes (docs/settle.md).

``compare FULL_DIR STOP_DIR SWEEP ...``: the same sweeps run full length (cubes in FULL_DIR) and with the
settled stop (STOP_DIR), at the same numerics. Per sweep: the points converged in both, how many settled,
whether each settled point kept its (period, symmetric) class, the largest relative difference of -u_bar,
P_bar and the amplitude, the periods and CPU time of each, and every point where a class differs or a
value differs by more than ``--rtol`` (1e-3).

``recheck CUBE ...``: the points of a cube that settled with period >= 2, run again from rest at this
checkout (the trajectory only, no dynamics): the same stop and class, or not. Only they can change when
the class test changes for periods above 1. Continuation sweeps are skipped (a point starts from its
neighbour's state).

    python benchmarks/settle_vs_full.py compare /path/full/cubes results/paper/cubes swim_A swim_mu_t
    python benchmarks/settle_vs_full.py recheck results/paper/cubes/band_staircase.zarr
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

CONVERGED = 1
VALUES = ("speed", "mean_power", "amplitude")


def _coords(ds: xr.Dataset, flat: int) -> dict:
    index = np.unravel_index(flat, ds.status.shape)
    return {d: round(float(ds[d].values[i]), 6) for d, i in zip(ds.status.dims, index, strict=True)}


def compare(full_dir: str, stop_dir: str, sweeps: list[str], rtol: float) -> None:
    for name in sweeps:
        full = xr.open_zarr(f"{full_dir}/{name}.zarr", chunks=None)
        stop = xr.open_zarr(f"{stop_dir}/{name}.zarr", chunks=None)
        both = (full.status.values.ravel() == CONVERGED) & (stop.status.values.ravel() == CONVERGED)
        settled = both & (stop.settled.values.ravel() == 1)
        same = (full.period.values.ravel() == stop.period.values.ravel()) & (
            full.symmetric.values.ravel() == stop.symmetric.values.ravel()
        )
        print(
            f"== {name}: {both.sum()} of {both.size} converged in both, {settled.sum()} settled and stopped"
        )
        print(
            f"   same (period, symmetric) class: {np.sum(same & settled)} of {settled.sum()} settled points"
        )
        cls = {
            k: (x.period.values.ravel(), x.symmetric.values.ravel())
            for k, x in (("full", full), ("stop", stop))
        }
        stopped_at = stop.periods_run.values.ravel()
        for flat in np.flatnonzero(settled & ~same):
            old_class, new_class = ((c[0][flat], c[1][flat]) for c in (cls["full"], cls["stop"]))
            print(
                f"   class differs at {_coords(full, flat)}: full {old_class}, stopped {new_class}",
                f"at {stopped_at[flat]:g}",
            )
        for var in VALUES:
            a, b = full[var].values.ravel(), stop[var].values.ravel()
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.abs(b - a) / np.abs(a)
            rel = np.where(settled & np.isfinite(a), rel, np.nan)
            if np.all(np.isnan(rel)):
                continue
            beyond = np.flatnonzero(rel > rtol)
            print(f"   {var}: largest {np.nanmax(rel):.2e}, median {np.nanmedian(rel):.2e}, "
                  f"beyond {rtol:g} at {beyond.size}")  # fmt: skip
            for flat in beyond:
                where = _coords(full, flat)
                print(
                    f"      {where}: full {a[flat]:.6g}, stopped {b[flat]:.6g} ({rel[flat]:.2e})",
                    f"at {stopped_at[flat]:g}",
                )
        periods = (np.nansum(stop.periods_run.values), np.nansum(full.periods_run.values))
        cpu = (np.nansum(stop.cpu_time.values), np.nansum(full.cpu_time.values))
        share = periods[0] / periods[1]
        print(
            f"   periods run, stop / full: {periods[0]:.0f} / {periods[1]:.0f} ({share:.3f});",
            f"CPU s {cpu[0]:.1f} / {cpu[1]:.1f}",
        )


def recheck(cubes: list[str]) -> None:
    from foilsweep.sweep.config import normalize_config
    from foilsweep.sweep.points import simulate_point

    for path in cubes:
        ds = xr.open_zarr(path, chunks=None)
        config = normalize_config(json.loads(ds.attrs["config"]))
        if config.get("continuation"):
            print(f"{path}: a continuation sweep, skipped")
            continue
        # the sweep's own point function, its dynamics (twin runs) left out: the stop does not depend on them
        config = dict(config, dynamics=dict(config.get("dynamics", {}), floquet=False, lyapunov=False))
        status, period = ds.status.values, ds.period.values
        for index in np.argwhere((status == CONVERGED) & (ds.settled.values == 1) & (period >= 2)):
            at = tuple(index)
            grid = {d: float(ds[d].values[i]) for d, i in zip(ds.status.dims, index, strict=True)}
            values, _ = simulate_point(grid, config)
            before = (float(ds.periods_run.values[at]), int(period[at]), bool(ds.symmetric.values[at]))
            now = (float(values["periods_run"]), int(values["period"]), bool(values["symmetric"]))
            verdict = "same" if before == now else "DIFFERENT"
            print(
                f"{path} {grid}: (periods run, period, symmetric) in the cube {before}, now {now}: {verdict}"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("compare")
    c.add_argument("full_dir")
    c.add_argument("stop_dir")
    c.add_argument("sweeps", nargs="+")
    c.add_argument("--rtol", type=float, default=1e-3)
    r = sub.add_parser("recheck")
    r.add_argument("cubes", nargs="+")
    args = parser.parse_args()
    if args.command == "compare":
        compare(args.full_dir, args.stop_dir, args.sweeps, args.rtol)
    else:
        recheck(args.cubes)


if __name__ == "__main__":
    main()
