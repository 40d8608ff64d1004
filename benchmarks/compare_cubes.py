"""Compare two cubes variable by variable and attribute by attribute, bit for bit: the check that a
refactoring left results unchanged. The point timings (``wall_time``, ``cpu_time``) and the history / commit
attributes are left out (they differ run to run). Exit status 0 when identical, 1 otherwise, with every
difference listed.

    python benchmarks/compare_cubes.py BEFORE.zarr AFTER.zarr

A changed variable is listed with how much it changed: for floating-point data the largest difference
relative to the variable's largest magnitude and the share of entries that differ (NaN in one cube only
counts as differing); for integer and flag data (status, period, settled, ...) the number of entries that
differ. That is the check when a change is meant to move results only within a tolerance.

When they differ, a point-by-point summary follows (``--summary``: only it, for many cubes at once): the
points that changed status (converged / failed), the settled counts, the points converged in both whose
period, symmetry or band class (``dynamics``) changed, and, at the points of period 1 in both, the
median and largest relative difference of the amplitude, swimming speed and mean power: what a kernel
change that moves results within the solver's tolerance did to a sweep.

    python benchmarks/compare_cubes.py --summary BEFORE_DIR AFTER_DIR NAME...   (BEFORE_DIR/NAME.zarr ...)
"""

import sys

import numpy as np
import xarray as xr

from foilsweep.sweep.cube import TIMING

SKIP_VARS = set(TIMING)
SKIP_ATTRS = {"history", "foilsweep_commit", "created", "wall_seconds"}


def how_much(u, w) -> str:
    if u.shape != w.shape:
        return f" (shapes {u.shape} and {w.shape})"
    if u.dtype.kind == "f":
        nan_u, nan_w = np.isnan(u), np.isnan(w)
        both = ~nan_u & ~nan_w
        scale = np.abs(u[both]).max() if both.any() else 0.0
        diff = np.abs(u[both] - w[both]).max() if both.any() else 0.0
        differing = int((both & (u != w)).sum() + (nan_u != nan_w).sum())
        rel = diff / scale if scale > 0 else diff
        return f": max |difference| {rel:.1e} of the largest |value|, {differing} of {u.size} entries"
    if u.dtype.kind in "iub":
        return f": {int((u != w).sum())} of {u.size} entries"
    return ""


def summary(x, y) -> str:
    """One line: how the points of two cubes of the same sweep moved (see the module docstring)."""
    status_x, status_y = x.status.values.ravel(), y.status.values.ravel()
    both = (status_x == 1) & (status_y == 1)
    parts = [
        f"{status_x.size} points",
        f"failed {int((status_x == 2).sum())} -> {int((status_y == 2).sum())}",
        f"status changed {int((status_x != status_y).sum())}",
    ]
    if "settled" in x and "settled" in y:
        settled = [
            int(np.where(st == 1, c.settled.values.ravel(), 0).sum())
            for st, c in ((status_x, x), (status_y, y))
        ]
        parts.append(f"settled {settled[0]} -> {settled[1]}")
    for name in ("period", "symmetric", "dynamics"):
        if name in x and name in y:
            u, w = x[name].values.ravel(), y[name].values.ravel()
            changed = both & (u != w) & ~(np.isnan(u) & np.isnan(w) if u.dtype.kind == "f" else False)
            parts.append(f"{name} changed {int(changed.sum())}")
    if "period" in x and "period" in y:
        regular = both & (x.period.values.ravel() == 1) & (y.period.values.ravel() == 1)
        for name in ("amplitude", "speed", "mean_power"):
            if name in x and name in y:
                u, w = x[name].values.ravel()[regular], y[name].values.ravel()[regular]
                ok = np.isfinite(u) & np.isfinite(w) & (u != 0)
                if ok.any():
                    rel = np.abs(w[ok] - u[ok]) / np.abs(u[ok])
                    parts.append(
                        f"{name} median {np.median(rel):.1e} max {rel.max():.1e} ({int(ok.sum())} period-1)"
                    )
    return ", ".join(parts)


def main(a, b):
    x, y = xr.open_zarr(a), xr.open_zarr(b)
    bad = []
    if set(x.data_vars) != set(y.data_vars):
        bad.append(f"variables differ: {set(x.data_vars) ^ set(y.data_vars)}")
    for v in sorted(set(x.data_vars) & set(y.data_vars) - SKIP_VARS):
        u, w = x[v].values, y[v].values
        same = u.shape == w.shape and np.array_equal(u, w, equal_nan=u.dtype.kind == "f")
        if not same:
            bad.append(f"{v}: values differ{how_much(u, w)}")
        if x[v].attrs != y[v].attrs:
            bad.append(f"{v}: attrs differ")
    for k in sorted(set(x.attrs) | set(y.attrs)):
        if k not in SKIP_ATTRS and x.attrs.get(k) != y.attrs.get(k):
            bad.append(f"attr {k}: {str(x.attrs.get(k))[:80]} != {str(y.attrs.get(k))[:80]}")
    print(a, b, "IDENTICAL" if not bad else "DIFFER")
    for line in bad:
        print("  ", line)
    if bad and "status" in x and "status" in y:
        print("   points:", summary(x, y))
    return 1 if bad else 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--summary"]:
        before, after, *names = sys.argv[2:]
        for name in names:
            x, y = (xr.open_zarr(f"{root}/{name}.zarr") for root in (before, after))
            print(f"{name}: {summary(x, y)}")
    else:
        sys.exit(main(sys.argv[1], sys.argv[2]))
