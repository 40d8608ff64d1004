"""Bifurcations along a sweep axis from a cube's Floquet variables (issue 13, item 5).

A cube made with ``dynamics: {floquet: true}`` holds, for every periodic point, the modulus and kind of the
leading multiplier rho of its N-period map (``floquet_modulus``, ``floquet_kind``) beside ``period``. Along
one axis (B, say) a periodic state loses stability where |rho| reaches 1:

- **fold** (saddle-node, the ends of the bistable resonance band): rho -> +1;
- **period doubling**: rho -> -1 (beyond it the period-2N orbit, whose multiplier leaves +1);
- **torus** (Neimark-Sacker): a complex pair crosses the unit circle (beyond it a quasi-periodic state).

:func:`multiplier_crossings` marks each such place between two grid points, at the zero of ln|rho| linear in
the axis coordinate:

- ``interpolated``: two neighbours of the same period on either side of |rho| = 1 (an unstable state was
  sampled, e.g. a continuation branch held past its end); kind from the two kinds (``unit_circle`` when they
  differ: refine the grid);
- ``extrapolated``: a sweep of attractors never samples the unstable side, the state changes instead (a
  jump to another branch, a period change or a non-periodic state). When the last two same-period,
  same-kind points before the change have ln|rho| rising towards 0 (and the point behind them, if of the
  same period and kind, lower still: a monotone trend, not a pair that straddles a jump itself) and its
  linear extrapolation reaches 0 between the last of them and the changed neighbour, the crossing is
  marked there. A period doubling can so be marked from both sides, once for each orbit. The kind is the
  multiplier's (real_positive: fold, real_negative: period doubling, complex: torus), except that a
  real-positive multiplier of a period-2N orbit next to a period-N one is that period doubling seen from
  the other side.

The markers are as good as the grid: a crossing whose multiplier moves non-linearly in ln|rho| between the
points is placed with that error, and a change with no same-period pair before it is not marked.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import xarray as xr

from .cubes import flag_codes

__all__ = ["CROSSING_KINDS", "Crossing", "multiplier_crossings"]

#: what a crossing can be
CROSSING_KINDS = ("fold", "period_doubling", "torus", "unit_circle")
_BY_KIND = {"real_positive": "fold", "real_negative": "period_doubling", "complex": "torus"}


class Crossing(NamedTuple):
    """One place where the leading multiplier reaches the unit circle along ``axis``.

    ``kind`` a :data:`CROSSING_KINDS` name, ``value`` the interpolated axis coordinate, ``lower``/``upper``
    the grid points it lies between, ``period`` the period N of the orbit whose multiplier it is, ``method``
    ``interpolated`` or ``extrapolated``, ``where`` the other dimensions' coordinates of the line."""

    kind: str
    value: float
    lower: float
    upper: float
    period: int
    method: str
    where: dict


def _kinds(cube: xr.Dataset) -> np.ndarray:
    codes = flag_codes(cube["floquet_kind"], "floquet_kind")
    names = {int(v): k for k, v in codes.items()}
    raw = np.asarray(cube["floquet_kind"].values).astype(int)
    return np.vectorize(lambda c: names.get(int(c), "undefined"), otypes=[object])(raw)


def multiplier_crossings(cube: xr.Dataset, axis: str = "B") -> list[Crossing]:
    """Every fold, period doubling and torus birth along ``axis`` of a cube with Floquet variables, for
    every line of the other dimensions (see the module's docstring for the rules). Only converged points
    count (``status`` converged) when the cube has a status. Sorted by line, then by value.

    ValueError naming what is missing: ``axis`` not a dimension, or the cube lacks ``floquet_modulus``,
    ``floquet_kind`` or ``period`` (a cube made without ``dynamics: {floquet: true}``).
    """
    if axis not in cube.dims:
        raise ValueError(f"axis {axis!r} is not a dimension of the cube (dims: {list(cube.dims)})")
    for name in ("floquet_modulus", "floquet_kind", "period"):
        if name not in cube:
            raise ValueError(
                f"the cube has no {name!r} variable: make it with dynamics: {{floquet: true}} (issue 13)"
            )
    cube = cube.sortby(axis)
    modulus = cube["floquet_modulus"].astype(float)
    ok = np.isfinite(modulus.values) & (np.asarray(cube["period"].values) > 0)
    if "status" in cube:
        ok &= np.asarray(cube["status"].values) == int(flag_codes(cube["status"], "status")["converged"])
    data = xr.Dataset(
        {
            "log": (modulus.dims, np.where(ok, np.log(np.where(ok, modulus.values, 1.0)), np.nan)),
            "period": (modulus.dims, np.where(ok, np.asarray(cube["period"].values), 0)),
            "kind": (modulus.dims, np.where(ok, _kinds(cube[["floquet_kind"]]), "undefined")),
        },
        coords={d: cube[d] for d in modulus.dims},
    ).transpose(..., axis)
    others = [d for d in data["log"].dims if d != axis]
    x = np.asarray(cube[axis].values, dtype=float)
    out: list[Crossing] = []
    for index in np.ndindex(*(data.sizes[d] for d in others)):
        where = {d: data[d].values[i].item() for d, i in zip(others, index, strict=True)}
        line = data.isel(dict(zip(others, index, strict=True)))
        out.extend(_line(x, line["log"].values, line["period"].values, line["kind"].values, where))
    return out


def _line(x, log, period, kind, where) -> list[Crossing]:
    out = []
    m = x.size

    def same(i, j):
        return 0 <= i < m and 0 <= j < m and period[i] > 0 and period[i] == period[j] and kind[i] == kind[j]

    def changed(i, j):
        """The state at j is not the continuation of i's towards |rho| = 1."""
        return period[j] != period[i] or kind[j] != kind[i] or not log[j] > log[i]

    for i in range(m - 1):
        j = i + 1
        if period[i] > 0 and period[i] == period[j] and (log[i] < 0) != (log[j] < 0):
            value = x[i] + (x[j] - x[i]) * (-log[i]) / (log[j] - log[i])
            name = _BY_KIND.get(kind[i], "unit_circle") if kind[i] == kind[j] else "unit_circle"
            out.append(Crossing(name, float(value), x[i], x[j], int(period[i]), "interpolated", where))
            continue
        # from the left: the pair (i - 1, i) extrapolated towards j; from the right: (j + 1, j) towards i
        for near, far, other in ((i, i - 1, j), (j, j + 1, i)):
            if not (same(near, far) and log[near] < 0 and log[near] > log[far] and changed(near, other)):
                continue
            beyond = 2 * far - near
            if same(far, beyond) and not log[beyond] < log[far]:
                continue  # no monotone trend behind the pair: it straddles a jump itself
            slope = (log[near] - log[far]) / (x[near] - x[far])
            value = x[near] - log[near] / slope
            lo, hi = sorted((x[near], x[other]))
            if not (lo <= value <= hi):
                continue
            name = _BY_KIND[kind[near]]
            if kind[near] == "real_positive" and period[other] > 0 and 2 * period[other] == period[near]:
                name = "period_doubling"
            out.append(Crossing(name, float(value), lo, hi, int(period[near]), "extrapolated", where))
    return sorted(out, key=lambda c: c.value if math.isfinite(c.value) else math.inf)
