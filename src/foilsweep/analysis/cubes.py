"""Reading a sweep cube: flag decoding, point selection, counts, and the reductions behind figures and fits.

Everything that takes a cube (see ``docs/sweeps.md``) and computes a number lives here, so the figures only
draw and the workflow's fits only compare. Status and every class-valued variable are CF flags: they are
decoded only through their ``flag_values`` / ``flag_meanings`` attributes (:func:`flag_codes`), never by
guessing an encoding. Moved here from ``foilsweep.figures`` (``_common``, ``free``, ``linear_comparison``),
which re-exports the old names.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import xarray as xr

from foilsweep import linear

from . import paper
from .derived import collapse_spread, powerlaw_fit, x_derivatives

__all__ = [
    "PARAMETER_DIMS",
    "flag_codes",
    "flag_mask",
    "converged",
    "status_counts",
    "settled_summary",
    "UNDER_RESOLVED_TURNING",
    "under_resolved",
    "only",
    "values",
    "fmt",
    "branch_names",
    "by_branch",
    "state_label",
    "point_state",
    "linear_solution",
    "tip_series",
    "scaling_fits",
    "boundary_layer_curves",
    "boundary_layer_fits",
]

PARAMETER_DIMS = ("A", "B", "mu_t", "mu_f")


# --- flags ------------------------------------------------------------------------------------------------


def flag_codes(variable: xr.DataArray, name: str | None = None) -> dict[str, object]:
    """{meaning: value} of a CF flag variable, from its ``flag_values`` and ``flag_meanings`` attributes.

    Raises ValueError naming the variable when either attribute is missing or they differ in length: a
    reader must not guess what the numbers mean (0 is *pending* in a sweep cube, not converged).
    """
    name = name or variable.name or "variable"
    meanings = variable.attrs.get("flag_meanings")
    codes = variable.attrs.get("flag_values")
    if meanings is None or codes is None:
        raise ValueError(
            f"{name!r} has no flag_values / flag_meanings attributes, so its values cannot be decoded "
            "(class-valued cube variables are CF flags)"
        )
    meanings = str(meanings).split()
    codes = list(np.atleast_1d(codes))
    if len(meanings) != len(codes):
        raise ValueError(f"{name!r}: {len(codes)} flag_values but {len(meanings)} flag_meanings")
    return dict(zip(meanings, codes, strict=True))


def flag_mask(variable: xr.DataArray, meaning: str, name: str | None = None) -> xr.DataArray:
    """Boolean mask of the points of flag ``variable`` whose value means ``meaning``."""
    codes = flag_codes(variable, name)
    if meaning not in codes:
        raise ValueError(
            f"{name or variable.name!r} has no flag meaning {meaning!r} (its meanings: {', '.join(codes)})"
        )
    return variable == codes[meaning]


def _status(cube: xr.Dataset) -> xr.DataArray:
    if "status" not in cube:
        raise ValueError("the cube has no 'status' variable: cannot tell converged points from the others")
    return cube["status"]


def converged(cube: xr.Dataset) -> xr.DataArray:
    """Boolean mask of the points whose simulation finished (status ``converged``)."""
    return flag_mask(_status(cube), "converged", "status")


def status_counts(cube: xr.Dataset) -> dict[str, int]:
    """Number of points of each status meaning, e.g. {"pending": 0, "converged": 9, "failed": 1}."""
    status = _status(cube)
    values_ = np.asarray(status.values)
    return {meaning: int(np.sum(values_ == code)) for meaning, code in flag_codes(status, "status").items()}


#: max_turning (rad) above which :func:`under_resolved` marks a point: the resolved states measured turned
#: at most 0.06 rad an interval, the unresolved ones at least 0.36 (docs/sweeps.md, "Is a point resolved?";
#: between the two the choice is a judgement, not a measurement)
UNDER_RESOLVED_TURNING = 0.2


def under_resolved(cube: xr.Dataset, threshold: float = UNDER_RESOLVED_TURNING) -> xr.DataArray | None:
    """Converged points whose foil turned more than ``threshold`` rad over one arclength interval in the
    analysed window (cube variable ``max_turning``): their state is not resolved at the cube's n, so their
    values may change at finer n. None for a cube without ``max_turning`` (made before it existed)."""
    if "max_turning" not in cube:
        return None
    return converged(cube) & (cube["max_turning"] > threshold)


def settled_summary(cube: xr.Dataset) -> dict | None:
    """The settle criterion over the converged points, or None for a cube without the ``settled`` flag.

    Keys: ``converged`` (points), ``settled`` / ``not_settled`` / ``not_judged`` (by the flag's meanings),
    ``judged`` (settled + not settled), ``periods_run`` (summed) and ``mean_periods_run``, ``periods_cap``
    (converged points times the cube's ``periods`` attribute) and ``stopped_early`` (settled before the
    cap; None without ``periods``). The report, the provenance and the figure titles all read this.
    """
    if "settled" not in cube:
        return None
    ok = converged(cube).values
    settled = cube["settled"]
    flags = np.asarray(settled.values)[ok]
    codes = flag_codes(settled, "settled")
    counts = {meaning: int(np.sum(flags == code)) for meaning, code in codes.items()}
    has_run = "periods_run" in cube
    run = np.asarray(cube["periods_run"].values)[ok] if has_run else np.full(flags.shape, np.nan)
    cap = float(cube.attrs.get("periods", math.nan))
    stopped = None
    if has_run and "periods" in cube.attrs:
        stopped = int(np.sum((flags == codes["settled"]) & (run < cap)))
    return {
        "converged": int(np.sum(ok)),
        **counts,
        "judged": int(flags.size - counts.get("not_judged", 0)),
        "periods_run": float(np.nansum(run)),
        "mean_periods_run": float(np.nanmean(run)) if run.size else float("nan"),
        "periods_cap": float(int(np.sum(ok)) * cap),
        "stopped_early": stopped,
    }


# --- selection --------------------------------------------------------------------------------------------


def only(cube: xr.Dataset, keep: Iterable[str] = (), **selection) -> xr.Dataset:
    """Select ``selection`` (nearest values) and drop every other length-1 parameter dimension.

    Raises ValueError naming the dimension if a parameter dimension not in ``keep`` has several values,
    so a figure never silently averages or picks from a cube built for another purpose.
    """
    keep = set(keep)
    for dim, value in selection.items():
        if dim in cube.dims:
            cube = cube.sel({dim: value}, method="nearest")
        elif dim in cube.coords and cube[dim].ndim == 0:
            continue
        else:
            raise ValueError(f"cube has no dimension {dim!r} to select {value!r} from")
    for dim in [d for d in PARAMETER_DIMS if d in cube.dims and d not in keep]:
        if cube.sizes[dim] != 1:
            raise ValueError(f"cube has {cube.sizes[dim]} values of {dim}; this figure expects one")
        cube = cube.isel({dim: 0})
    return cube


def values(cube: xr.Dataset, dim: str) -> np.ndarray:
    """The coordinate values of a dimension as a float array."""
    return np.asarray(cube[dim].values, dtype=float)


def fmt(value: float) -> str:
    """Compact number for fit keys, titles and legends (0.05, 3.05, 100)."""
    return f"{float(value):.3g}"


def branch_names(cube: xr.Dataset) -> list[str]:
    """The branch labels of a continuation cube, or [None] if it has no branch dimension."""
    if "branch" not in cube.dims:
        return [None]
    return [str(b) for b in cube["branch"].values]


def by_branch(cube: xr.Dataset, branch):
    """The part of the cube on one branch (the cube itself when it has no branch dimension)."""
    if branch is None or "branch" not in cube.dims:
        return cube
    return cube.sel(branch=branch)


# --- dynamical states -------------------------------------------------------------------------------------


def state_label(period: int, symmetric: bool | None) -> str:
    """Short text of a dynamical state: "non-periodic", "sym P1", "asym P13" (legends and comparisons)."""
    if period is None or period <= 0:
        return "non-periodic"
    return f"{'sym' if symmetric else 'asym'} P{int(period)}"


def point_state(point: xr.Dataset) -> tuple[int, bool | None]:
    """(period, symmetric) of one point; period 0 (and symmetric None) when it is not periodic."""
    p = int(point["period"].values) if np.isfinite(point["period"].values) else 0
    return (p, bool(point["symmetric"].values) if p > 0 else None)


# --- Appendix B: runs against the linear solution ---------------------------------------------------------


def linear_solution(A: float, B: float, initial: str = "paper") -> linear.LinearCantilever:
    """The Appendix B solution for heave amplitude A, rigidity B and initial state "paper" or "periodic"."""
    if initial == "paper":
        y0, y_t0 = linear.paper_initial_state(A)
    elif initial == "periodic":
        y0, y_t0 = linear.periodic_initial_state(A, B)
    else:
        raise ValueError(f"initial must be 'paper' or 'periodic' for a linear comparison, got {initial!r}")
    return linear.LinearCantilever(A, B, y0, y_t0)


def tip_series(source: xr.Dataset) -> list[dict]:
    """Free-end y(t) runs from a trajectory (``y(t, s)``, attributes A, B, initial) or from a cube with
    ``tip_y`` (one run per converged grid point; t = periods - window + sample). Each run: dict(t, y, A, B,
    mu, initial)."""
    if "tip_y" not in source:
        t = np.asarray(source["t"].values, dtype=float)
        y = np.asarray(source["y"].isel(s=-1).values, dtype=float)
        attrs = source.attrs
        return [
            dict(
                t=t,
                y=y,
                A=float(attrs["A"]),
                B=float(attrs["B"]),
                mu=float(attrs.get("mu_t", 0.0)),
                initial=attrs.get("initial", "paper"),
            )
        ]
    offset = float(source.attrs.get("periods", 0)) - float(source.attrs.get("window", 0))
    t = offset + np.asarray(source["sample"].values, dtype=float)
    runs = []
    stacked = source["tip_y"].stack(point=[d for d in source["tip_y"].dims if d != "sample"])
    ok = converged(source).stack(point=list(stacked.indexes["point"].names))
    for k in range(stacked.sizes["point"]):
        if not bool(ok.isel(point=k)):
            continue
        one = stacked.isel(point=k)
        y = np.asarray(one.values, dtype=float)
        keep = np.isfinite(y)
        runs.append(
            dict(
                t=t[keep],
                y=y[keep],
                A=float(one["A"].values),
                B=float(one["B"].values),
                mu=float(one["mu_t"].values),
                initial=source.attrs.get("initial", "paper"),
            )
        )
    return runs


# --- free locomotion: scaling and boundary layer ----------------------------------------------------------


def scaling_fits(cube: xr.Dataset, mu_t_min: float = 10.0, mu_t_max: float = math.inf) -> dict:
    """Power-law fits -u ~ mu_t^a and P ~ mu_t^b for each B over mu_t_min <= mu_t <= mu_t_max (converged
    points with -u > 0): {B: {"speed": fit, "power": fit}} with fits from :func:`derived.powerlaw_fit`."""
    cube = only(cube, keep=("B", "mu_t"))
    out = {}
    for b in values(cube, "B"):
        part = cube.sel(B=b)
        mu_t = values(part, "mu_t")
        ok = converged(part).values & (mu_t >= mu_t_min) & (mu_t <= mu_t_max * (1 + 1e-9))
        out[float(b)] = {
            "speed": powerlaw_fit(mu_t[ok], part["speed"].values[ok]),
            "power": powerlaw_fit(mu_t[ok], part["mean_power"].values[ok]),
        }
    return out


def boundary_layer_curves(cube: xr.Dataset, phase_index: int = 0) -> list[dict]:
    """For each mu_t: x - X0, d_x y and d_x^4 y along the body at one phase of the stored period (default
    the first, t = integer), from the shape at the arclength nodes (``analysis.shape_derivatives``).
    Points whose body turns vertical (y not a function of x) are left out."""
    cube = only(cube, keep=("mu_t",))
    curves = []
    ok = converged(cube)
    s = values(cube, "s")
    for mu_t in values(cube, "mu_t"):
        if not bool(ok.sel(mu_t=mu_t)):
            continue
        point = cube.sel(mu_t=mu_t)
        sx = np.asarray(point["shape_x"].isel(phase=phase_index).values, dtype=float)
        sy = np.asarray(point["shape_y"].isel(phase=phase_index).values, dtype=float)
        try:
            d = x_derivatives(s, sx, sy)
        except ValueError:
            continue
        curves.append(dict(mu_t=float(mu_t), x=sx - sx[0], dydx=d[1], d4y=d[4]))
    return curves


#: the paper's rescalings of fig:boundarylayer(b), (c): x mu_t^(1/3), d_x y mu_t^(1/4), d_x^4 y mu_t^(-3/4)
LAYER_X_SCALE = -paper.WIDTH_EXPONENT.value
LAYER_SLOPE_SCALE = -paper.SLOPE_EXPONENT.value
LAYER_FOURTH_SCALE = -paper.FOURTH_EXPONENT.value


def boundary_layer_fits(curves: list[dict], xi_max: float = 2.0, interior: float = 0.25) -> dict:
    """Numbers for the boundary-layer claims: exponents of rms d_x y and of |d_x^4 y| near x = 0 against
    mu_t, and the collapse spread of the rescaled curves on xi = x mu_t^(1/3) in [0, xi_max] against the
    spread of the raw curves on the same x range (smaller is better collapse)."""
    mu_t = np.array([c["mu_t"] for c in curves])
    slope_rms = np.array([np.sqrt(np.mean(c["dydx"] ** 2)) for c in curves])
    fourth = []
    for c in curves:
        near = c["x"] <= interior * max(c["x"].max(), 1e-12)
        fourth.append(np.max(np.abs(c["d4y"][near])) if near.any() else np.nan)
    xi_top = min([xi_max] + [c["x"].max() * c["mu_t"] ** LAYER_X_SCALE for c in curves]) if curves else xi_max
    scaled_1 = [
        (c["x"] * c["mu_t"] ** LAYER_X_SCALE, c["dydx"] * c["mu_t"] ** LAYER_SLOPE_SCALE) for c in curves
    ]
    scaled_4 = [
        (c["x"] * c["mu_t"] ** LAYER_X_SCALE, c["d4y"] * c["mu_t"] ** LAYER_FOURTH_SCALE) for c in curves
    ]
    # the raw curves over the physical x range the scaled window covers at the smallest mu_t
    x_top = min([1.0] + [c["x"].max() for c in curves]) if curves else 1.0
    if curves:
        x_top = min(x_top, xi_top / mu_t.min() ** LAYER_X_SCALE)
    raw_1 = [(c["x"], c["dydx"]) for c in curves]
    return {
        "slope_exponent": powerlaw_fit(mu_t, slope_rms),
        "fourth_exponent": powerlaw_fit(mu_t, np.array(fourth)),
        "collapse_slope_scaled": collapse_spread(scaled_1, xi_top),
        "collapse_fourth_scaled": collapse_spread(scaled_4, xi_top),
        "collapse_slope_raw": collapse_spread(raw_1, x_top),
        "xi_max": float(xi_top),
    }
