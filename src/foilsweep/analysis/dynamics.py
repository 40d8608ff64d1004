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

import json
import math
from typing import NamedTuple

import numpy as np
import xarray as xr

from . import paper
from .cubes import converged, flag_codes

__all__ = [
    "CROSSING_KINDS",
    "Crossing",
    "NON_PERIODIC",
    "band_staircase",
    "class_fractions",
    "multiplier_crossings",
]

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


# --------------------------------------------------------------------------------------------------------
# The band study (issue 13, item 6): lambda_1, rotation number and class along B, locking windows


#: the classes that are not periodic (the paper's one word "non-periodic")
NON_PERIODIC = ("quasiperiodic", "chaotic", "unsettled")
#: largest denominator q of a plateau's p/q (the section holds ~150 points: q much larger is not resolved)
PLATEAU_Q_MAX = 50
#: a jump of the rotation number larger than this between neighbours is another state, not a crossing
ROTATION_JUMP = 0.05
#: a rotation number whose halves differ by this or more says nothing about where p/N is crossed
CROSSING_ROTATION_ERROR = 1e-2


def _flag_names(var: xr.DataArray, name: str) -> np.ndarray:
    codes = flag_codes(var, name)
    names = {int(v): k for k, v in codes.items()}
    raw = np.asarray(var.values).astype(int)
    return np.vectorize(lambda c: names.get(int(c), "not_classified"), otypes=[object])(raw)


def _lyapunov_periods(cube: xr.Dataset) -> int | None:
    """P of the cube's config (dynamics.lyapunov_periods), which sets the zero band of lambda_1."""
    config = cube.attrs.get("config")
    if isinstance(config, str):
        try:
            config = json.loads(config)
        except ValueError:
            config = None
    if isinstance(config, dict):
        value = (config.get("dynamics") or {}).get("lyapunov_periods")
        if value:
            return int(value)
    return None


def _rational(value: float, tol: float, q_max: int) -> tuple[int, int] | None:
    """The p/q (q <= q_max, smallest q first, p/q in [0, 1]) within tol of value, or None."""
    if not math.isfinite(value):
        return None
    for q in range(1, q_max + 1):
        p = int(round(value * q))
        if abs(value - p / q) <= tol and math.gcd(p, q) == 1:
            return (p % q, q) if q > 1 else (0, 1)
    return None


def band_staircase(
    cube: xr.Dataset,
    axis: str = "B",
    *,
    q_max: int = PLATEAU_Q_MAX,
    rotation_tol: float | None = None,
    min_run: int = 2,
    paper_states: dict | None = None,
) -> dict:
    """The numbers of the band study along ``axis`` of a one-line cube made with ``dynamics: {floquet:
    true}`` (the other dimensions of size 1): what ``fig:bandstaircase`` draws and ``fit band`` reports.

    Returns a dict with

    - ``B`` (sorted axis values of the converged points) and per point ``dynamics`` (class name), ``period``,
      ``symmetric``, ``lyapunov``, ``lyapunov_error``, ``zero_band`` (3 sigma + ln(P)/P, the class's band
      around 0), ``floquet_exponent`` (ln|rho_1| / N of the periodic points: their lambda_1),
      ``rotation_number``, ``rotation_error``, ``label`` (the plateau p/q the point sits on, "" if none);
    - ``counts`` and ``fractions`` of each class over the classified converged points, and ``failed_points``
      (status failed, not classified);
    - ``lyapunov_range`` of the non-periodic points (min and max lambda_1 with their B and errors), and
      ``unsettled_split``: unsettled points with lambda_1 inside the zero band (no converged rotation), below
      it (still contracting, or a period above the tested ones) and above;
    - ``windows``: maximal runs of consecutive points sitting on the same rational p/q (q <= ``q_max``):
      a periodic point of period N sits on its exact p/N; a non-periodic one when its rotation number is
      converged (``rotation_error`` < ``rotation_tol``, the class's threshold) and within ``rotation_tol``
      of p/q. A run counts if it holds a periodic point or at least ``min_run`` points (one converged
      rotation number close to some p/q is likely by chance: the Farey fractions of q <= 50 are 1e-3 apart).
      Each with p, q, the first and last B, ``width_min`` (their distance) and ``width_max`` (between the
      neighbours outside the run), the member classes, periods and symmetry;
    - ``paper_states``: for each period-N > 1 state of the paper (default
      :data:`foilsweep.analysis.paper.ORBIT_STATES`) inside the B range, ours at the nearest point and
      where our rotation number passes through a p/N (gcd(p, N) = 1) nearest to the paper's B: between
      neighbours whose rotation numbers bracket it, differ by less than :data:`ROTATION_JUMP` and are
      both known to better than :data:`CROSSING_ROTATION_ERROR` (halves' difference), linearly
      interpolated, with that pair's larger error and classes (None when our rotation number passes no
      p/N), and the B where we found period N at all;
    - ``crossings``: :func:`multiplier_crossings` along the axis, as dicts.

    ValueError when the cube has no ``dynamics`` or ``rotation_number`` variable (made without
    ``dynamics: {floquet: true}``) or more than one line.
    """
    for name in ("dynamics", "rotation_number", "rotation_error", "lyapunov", "lyapunov_error", "period"):
        if name not in cube:
            raise ValueError(
                f"the cube has no {name!r} variable: make it with dynamics: {{floquet: true}} (issue 13)"
            )
    if axis not in cube.dims:
        raise ValueError(f"axis {axis!r} is not a dimension of the cube (dims: {list(cube.dims)})")
    extra = [d for d in cube["dynamics"].dims if d != axis and cube.sizes[d] > 1]
    if extra:
        raise ValueError(f"band_staircase needs one line along {axis!r}; the cube also spans {extra}")
    cube = cube.sortby(axis)
    line = cube.squeeze([d for d in cube["dynamics"].dims if d != axis], drop=False)
    rotation_tol = ROTATION_TOL_DEFAULT if rotation_tol is None else float(rotation_tol)
    ok = np.asarray(converged(line).values, bool) if "status" in line else np.ones(line.sizes[axis], bool)
    classes_all = _flag_names(line["dynamics"], "dynamics")
    failed_points = int((~ok).sum())
    keep = ok & (classes_all != "not_classified")
    B = np.asarray(line[axis].values, float)[keep]
    classes = classes_all[keep]
    period = np.asarray(line["period"].values)[keep].astype(int)
    symmetric = (
        np.asarray(line["symmetric"].values)[keep].astype(bool)
        if "symmetric" in line
        else np.zeros(B.size, bool)
    )
    lam = np.asarray(line["lyapunov"].values, float)[keep]
    lam_err = np.asarray(line["lyapunov_error"].values, float)[keep]
    rho = np.asarray(line["rotation_number"].values, float)[keep]
    rho_err = np.asarray(line["rotation_error"].values, float)[keep]
    modulus = (
        np.asarray(line["floquet_modulus"].values, float)[keep]
        if "floquet_modulus" in line
        else np.full(B.size, np.nan)
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        floquet_exponent = np.where(period > 0, np.log(modulus) / np.maximum(period, 1), np.nan)
    P = _lyapunov_periods(cube)
    allowance = math.log(P) / P if P else 0.0
    zero_band = 3.0 * lam_err + allowance

    counts = {name: int((classes == name).sum()) for name in _CLASS_ORDER}
    total = int(B.size)
    fractions = {name: (counts[name] / total if total else math.nan) for name in _CLASS_ORDER}

    nonp = np.isin(classes, NON_PERIODIC) & np.isfinite(lam)
    if nonp.any():
        i_lo = int(np.flatnonzero(nonp)[np.argmin(lam[nonp])])
        i_hi = int(np.flatnonzero(nonp)[np.argmax(lam[nonp])])
        lyapunov_range = dict(
            min=float(lam[i_lo]),
            min_error=float(lam_err[i_lo]),
            min_B=float(B[i_lo]),
            max=float(lam[i_hi]),
            max_error=float(lam_err[i_hi]),
            max_B=float(B[i_hi]),
            median=float(np.median(lam[nonp])),
            points=int(nonp.sum()),
            within_zero_band=int((np.abs(lam[nonp]) <= zero_band[nonp]).sum()),
        )
    else:
        lyapunov_range = dict(points=0)
    uns = (classes == "unsettled") & np.isfinite(lam)
    unsettled_split = dict(
        zero=int((uns & (np.abs(lam) <= zero_band)).sum()),
        negative=int((uns & (lam < -zero_band)).sum()),
        positive=int((uns & (lam > zero_band)).sum()),
    )

    labels: list[tuple[int, int] | None] = []
    for i in range(B.size):
        if period[i] > 0 and math.isfinite(rho[i]):
            labels.append(_rational(rho[i], 0.5 / period[i] ** 2, period[i]))
        elif classes[i] in NON_PERIODIC and math.isfinite(rho_err[i]) and rho_err[i] < rotation_tol:
            labels.append(_rational(rho[i], rotation_tol, q_max))
        else:
            labels.append(None)
    windows = []
    i = 0
    while i < B.size:
        j = i
        while j + 1 < B.size and labels[i] is not None and labels[j + 1] == labels[i]:
            j += 1
        members = range(i, j + 1)
        if labels[i] is not None and (any(period[k] > 0 for k in members) or j - i + 1 >= min_run):
            p, q = labels[i]
            outer_lo = B[i - 1] if i > 0 else B[i]
            outer_hi = B[j + 1] if j + 1 < B.size else B[j]
            windows.append(
                dict(
                    p=p,
                    q=q,
                    rotation=p / q,
                    lower=float(B[i]),
                    upper=float(B[j]),
                    width_min=float(B[j] - B[i]),
                    width_max=float(outer_hi - outer_lo),
                    points=j - i + 1,
                    classes=sorted({str(classes[k]) for k in members}),
                    periods=sorted({int(period[k]) for k in members}),
                    symmetric=sorted({bool(symmetric[k]) for k in members if period[k] > 0}),
                )
            )
        i = j + 1

    states = paper.ORBIT_STATES if paper_states is None else paper_states
    placed = []
    for b_paper, (n_paper, sym_paper) in sorted(states.items(), reverse=True):
        if n_paper <= 1 or B.size == 0 or not (B.min() - 1e-12 <= b_paper <= B.max() + 1e-12):
            continue
        k = int(np.argmin(np.abs(B - b_paper)))
        best = None
        for a in range(B.size - 1):
            r0, r1 = rho[a], rho[a + 1]
            if not (math.isfinite(r0) and math.isfinite(r1)) or abs(r1 - r0) >= ROTATION_JUMP:
                continue
            pair_error = max(rho_err[a], rho_err[a + 1])
            if not pair_error < CROSSING_ROTATION_ERROR:
                continue
            for p in range(n_paper + 1):
                if math.gcd(p, n_paper) != 1:
                    continue
                target = p / n_paper
                if min(r0, r1) <= target <= max(r0, r1):
                    x = B[a] if r1 == r0 else B[a] + (B[a + 1] - B[a]) * (target - r0) / (r1 - r0)
                    if best is None or abs(x - b_paper) < abs(best["B"] - b_paper):
                        best = dict(
                            B=float(x),
                            p=p,
                            q=n_paper,
                            distance=float(x - b_paper),
                            rotation_error=float(pair_error),
                            classes=sorted({str(classes[a]), str(classes[a + 1])}),
                        )
        placed.append(
            dict(
                paper_B=float(b_paper),
                period=int(n_paper),
                symmetric=sym_paper,
                ours_B=float(B[k]),
                ours_class=str(classes[k]),
                ours_period=int(period[k]),
                ours_rotation=float(rho[k]),
                ours_rotation_error=float(rho_err[k]),
                rotation_crossing=best,
                found_at=[float(b) for b in B[period == n_paper]],
            )
        )

    crossings = [
        dict(kind=c.kind, value=c.value, lower=c.lower, upper=c.upper, period=c.period, method=c.method)
        for c in (multiplier_crossings(cube, axis) if "floquet_modulus" in cube else [])
    ]
    return dict(
        B=B,
        dynamics=classes,
        period=period,
        symmetric=symmetric,
        lyapunov=lam,
        lyapunov_error=lam_err,
        zero_band=zero_band,
        rotation_number=rho,
        rotation_error=rho_err,
        floquet_exponent=floquet_exponent,
        label=np.array(["" if lab is None else f"{lab[0]}/{lab[1]}" for lab in labels], dtype=object),
        lyapunov_periods=P,
        counts=counts,
        fractions=fractions,
        total=total,
        failed_points=failed_points,
        lyapunov_range=lyapunov_range,
        unsettled_split=unsettled_split,
        windows=windows,
        paper_states=placed,
        crossings=crossings,
        spacing=float(np.median(np.diff(B))) if B.size > 1 else math.nan,
    )


_CLASS_ORDER = ("periodic", "quasiperiodic", "chaotic", "unsettled", "failed")
#: the class's rotation threshold (foilsweep.dynamics.ROTATION_TOL), repeated so the analysis layer does not
#: import the solver; tests check that the two agree
ROTATION_TOL_DEFAULT = 1e-4


def class_fractions(band: dict, lower: float, upper: float) -> dict:
    """Counts and fractions of each class among a :func:`band_staircase` result's points with
    lower <= B < upper (``points``: how many; fractions NaN when none)."""
    B = np.asarray(band["B"], float)
    inside = (B >= lower - 1e-12) & (B < upper - 1e-12)
    classes = np.asarray(band["dynamics"])[inside]
    total = int(inside.sum())
    counts = {name: int((classes == name).sum()) for name in _CLASS_ORDER}
    return dict(
        lower=float(lower),
        upper=float(upper),
        points=total,
        counts=counts,
        fractions={k: (v / total if total else math.nan) for k, v in counts.items()},
    )
