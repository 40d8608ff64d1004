"""Leading-edge boundary layer: derivatives of y with respect to x along the body, rescalings, collapse.

The paper (fig:boundarylayer) plots ∂x y and ∂x⁴ y against x near the leading edge and finds that
x mu_t^(1/3), ∂x y mu_t^(1/4) and ∂x⁴ y mu_t^(-3/4) collapse. The derivatives here are with respect to the
horizontal coordinate x, not arclength s: with the tangent angle theta(s) (x_s = cos theta, y_s = sin theta)
and curvature kappa = theta_s, d/dx = sec(theta) d/ds gives exactly

    y_x    = tan theta
    y_xx   = kappa sec³theta
    y_xxx  = sec⁴theta (kappa_s + 3 kappa² tan theta)
    y_xxxx = sec⁵theta (kappa_ss + 10 kappa kappa_s tan theta + 12 kappa³ tan²theta + 3 kappa³ sec²theta),

so only theta, kappa and two s-derivatives of kappa are needed, taken by 9-point finite differences on the
uniform nodes (eighth order inside, one-sided near the ends). The curvature is best taken from the
trajectory's own ``kappa`` (two differentiations fewer). Measured on a smooth test shape with slopes up
to 0.6, relative to max |y_xxxx|: from the shape alone 1e-1 (n = 32), 8e-4 (n = 64), 2e-4 (n = 128) at
the end nodes and 1e-5 inside at n = 64; with the curvature given 7e-3, 2e-4, 2e-7 at the ends. All
lengths are in foil lengths.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
import xarray as xr

from . import paper
from .window import _check_dataset, _positive, trailing, values_at

__all__ = [
    "ShapeDerivatives",
    "shape_derivatives",
    "boundary_layer",
    "rescale_boundary_layer",
    "collapse_metric",
    "PAPER_EXPONENTS",
]

#: The paper's rescalings (width, slope, fourth derivative): x mu^(1/3), y_x mu^(1/4), y_xxxx mu^(-3/4),
#: the negatives of its scalings in :mod:`foilsweep.analysis.paper` (width ~ mu^(-1/3), y_x ~ mu^(-1/4),
#: y_xxxx ~ mu^(3/4))
PAPER_EXPONENTS = (
    -paper.WIDTH_EXPONENT.value,
    -paper.SLOPE_EXPONENT.value,
    -paper.FOURTH_EXPONENT.value,
)

_STENCIL = 9


@lru_cache(maxsize=64)
def _weights(offsets: tuple[int, ...], order: int) -> np.ndarray:
    """Finite-difference weights for the ``order``-th derivative on integer offsets (unit spacing)."""
    o = np.array(offsets, dtype=float)
    V = np.vander(o, increasing=True).T  # V[p, j] = o_j^p
    rhs = np.zeros(len(o))
    rhs[order] = float(np.prod(np.arange(1, order + 1)))
    return np.linalg.solve(V, rhs)


def _derivative(f: np.ndarray, h: float, order: int) -> np.ndarray:
    """``order``-th derivative along the last axis of samples on a uniform grid of spacing ``h``."""
    n = f.shape[-1]
    width = min(_STENCIL, n)
    if width <= order:
        raise ValueError(f"need more than {order} nodes for derivative order {order}")
    out = np.empty_like(f, dtype=float)
    half = width // 2
    for j in range(n):
        start = min(max(j - half, 0), n - width)
        offsets = tuple(range(start - j, start - j + width))
        w = _weights(offsets, order)
        out[..., j] = f[..., start : start + width] @ w
    return out / h**order


class ShapeDerivatives(NamedTuple):
    """x-derivatives of y along the body at the nodes (arrays shaped like the input)."""

    x: np.ndarray
    y_x: np.ndarray
    y_xx: np.ndarray
    y_xxx: np.ndarray
    y_xxxx: np.ndarray


def shape_derivatives(s, x, y, kappa=None) -> ShapeDerivatives:
    """Derivatives of y with respect to x along a body given at uniform arclength nodes.

    Parameters
    ----------
    s : array_like, shape (n + 1,)
        Uniform arclength nodes.
    x, y : array_like, shape (..., n + 1)
        Positions at the nodes (any leading dimensions, e.g. time).
    kappa : array_like, optional
        Curvature theta_s at the nodes; if omitted it is computed from the shape by finite differences of
        the tangent angle (one more differentiation, so slightly less accurate).

    Returns
    -------
    ShapeDerivatives
        x and y_x, y_xx, y_xxx, y_xxxx at the nodes. The body must not turn vertical (|theta| < π/2).
    """
    s = np.asarray(s, dtype=float)
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if s.ndim != 1 or s.size < 5:
        raise ValueError("s must be a 1-D array of at least 5 nodes")
    h = float(s[1] - s[0])
    if np.any(np.abs(np.diff(s) - h) > 1e-9 * abs(h)):
        raise ValueError("s must be uniformly spaced")
    if x.shape != y.shape or x.shape[-1] != s.size:
        raise ValueError("x and y must have the same shape, with last axis the nodes s")
    theta = np.unwrap(np.arctan2(_derivative(y, h, 1), _derivative(x, h, 1)), axis=-1)
    if np.any(np.abs(theta) >= np.pi / 2):
        raise ValueError("x, y: the body turns vertical (|theta| >= π/2), y is not a function of x")
    if kappa is None:
        kappa = _derivative(theta, h, 1)
    else:
        kappa = np.asarray(kappa, dtype=float)
        if kappa.shape != x.shape:
            raise ValueError("kappa must have the shape of x")
    k_s = _derivative(kappa, h, 1)
    k_ss = _derivative(kappa, h, 2)
    tan = np.tan(theta)
    sec = 1.0 / np.cos(theta)
    y_x = tan
    y_xx = kappa * sec**3
    y_xxx = sec**4 * (k_s + 3 * kappa**2 * tan)
    y_xxxx = sec**5 * (k_ss + 10 * kappa * k_s * tan + 12 * kappa**3 * tan**2 + 3 * kappa**3 * sec**2)
    return ShapeDerivatives(x, y_x, y_xx, y_xxx, y_xxxx)


def boundary_layer(
    ds: xr.Dataset, t: float | None = None, periods=None, envelope: bool = False, source: str = "auto"
) -> xr.Dataset:
    """∂x y and ∂x⁴ y along the body as functions of xi = x - X0 (distance from the leading edge).

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory with ``x``, ``y`` (and ``kappa`` for ``source="kappa"``).
    t : float, optional
        Snapshot time (interpolated if not saved); default the last saved time. Ignored with ``envelope``.
    periods : float, optional
        Window for ``envelope`` (default: the second half of the run).
    envelope : bool
        If True, return the largest |y_x| and |y_xxxx| over the window at each node, against the time-mean xi:
        a time-independent profile for comparing runs.
    source : {"auto", "shape", "kappa"}
        Curvature from ``ds.kappa`` or from the (x, y) shape. ``"auto"`` (default) uses ``ds.kappa`` when it
        is present and agrees with the shape's curvature to 5 % of its largest value (guarding against a
        different sign convention), else the shape.

    Returns
    -------
    xarray.Dataset
        Dim ``s``; variables ``xi``, ``y_x``, ``y_xxxx`` (all "1").
    """
    source_arg = source
    if source not in ("auto", "shape", "kappa"):
        raise ValueError(f"source must be 'auto', 'shape' or 'kappa', got {source!r}")
    needed = ("x", "y", "kappa") if source == "kappa" else ("x", "y")
    _check_dataset(ds, needed, dims=("t", "s"))
    if source == "auto":
        source = "kappa" if "kappa" in ds.data_vars else "shape"
    s = np.asarray(ds.s.values, dtype=float)
    if envelope:
        w = trailing(ds, periods)
        x = np.asarray(w.x.transpose("t", "s").values, dtype=float)
        y = np.asarray(w.y.transpose("t", "s").values, dtype=float)
        kap = np.asarray(w.kappa.transpose("t", "s").values, dtype=float) if source == "kappa" else None
    else:
        when = float(ds.t.values[-1]) if t is None else float(t)
        x = values_at(ds.x, [when])[0]
        y = values_at(ds.y, [when])[0]
        kap = values_at(ds.kappa, [when])[0] if source == "kappa" else None
    d = shape_derivatives(s, x, y, kap)
    if kap is not None and source_arg == "auto":
        from_shape = shape_derivatives(s, x, y).y_xx
        if np.max(np.abs(from_shape - d.y_xx)) > 0.05 * max(np.max(np.abs(from_shape)), 1e-12):
            d, source = shape_derivatives(s, x, y), "shape"
    xi = x - x[..., :1]
    if envelope:
        xi, y_x, y_4 = xi.mean(axis=0), np.abs(d.y_x).max(axis=0), np.abs(d.y_xxxx).max(axis=0)
        kind = "largest |.| over the window"
    else:
        y_x, y_4 = d.y_x, d.y_xxxx
        kind = "snapshot"
    return xr.Dataset(
        {
            "xi": ("s", xi, {"long_name": "horizontal distance from the leading edge", "units": "1"}),
            "y_x": ("s", y_x, {"long_name": f"slope dy/dx ({kind})", "units": "1"}),
            "y_xxxx": ("s", y_4, {"long_name": f"fourth derivative d4y/dx4 ({kind})", "units": "1"}),
        },
        coords={"s": s},
        attrs={"mu_t": ds.attrs.get("mu_t", np.nan), "source": source},
    )


def rescale_boundary_layer(
    profile: xr.Dataset, mu_t: float | None = None, exponents=PAPER_EXPONENTS
) -> xr.Dataset:
    """Rescaled variables X = xi mu_t^p, Y1 = y_x mu_t^q, Y4 = y_xxxx mu_t^r with (p, q, r) = ``exponents``.

    The default exponents are the paper's (1/3, 1/4, -3/4); ``mu_t`` defaults to ``profile.attrs["mu_t"]``.
    """
    mu = _positive("mu_t", profile.attrs.get("mu_t") if mu_t is None else mu_t)
    p, q, r = (float(e) for e in exponents)
    return xr.Dataset(
        {
            "X": ("s", profile.xi.values * mu**p, {"long_name": f"xi mu_t^{p:.4g}", "units": "1"}),
            "Y1": ("s", profile.y_x.values * mu**q, {"long_name": f"y_x mu_t^{q:.4g}", "units": "1"}),
            "Y4": ("s", profile.y_xxxx.values * mu**r, {"long_name": f"y_xxxx mu_t^{r:.4g}", "units": "1"}),
        },
        coords={"s": profile.s.values},
        attrs={"mu_t": mu, "exponents": (p, q, r)},
    )


def collapse_metric(curves, x_range: tuple[float, float] | None = None, points: int = 200) -> float:
    """How well curves (X_k, F_k) collapse: RMS spread across curves over RMS value, on their common X range.

    Each curve is linearly interpolated onto ``points`` stations of the X range they all cover (optionally
    narrowed to ``x_range``). The result is sqrt(mean_X var_k F) / sqrt(mean_X mean_k F²): 0 for a perfect
    collapse, of order 1 for unrelated curves. Dimensionless.
    """
    curves = [(np.asarray(X, dtype=float), np.asarray(F, dtype=float)) for X, F in curves]
    if len(curves) < 2:
        raise ValueError("curves must hold at least two (X, F) pairs")
    for X, F in curves:
        if X.shape != F.shape or X.ndim != 1 or X.size < 2:
            raise ValueError("curves: each pair must be two 1-D arrays of equal length >= 2")
    lo = max(float(np.min(X)) for X, _ in curves)
    hi = min(float(np.max(X)) for X, _ in curves)
    if x_range is not None:
        lo, hi = max(lo, float(x_range[0])), min(hi, float(x_range[1]))
    if not hi > lo:
        raise ValueError("curves: their X ranges (within x_range) do not overlap")
    grid = np.linspace(lo, hi, int(points))
    values = []
    for X, F in curves:
        order = np.argsort(X)
        values.append(np.interp(grid, X[order], F[order]))
    V = np.array(values)
    spread = np.sqrt(np.mean(np.var(V, axis=0)))
    size = np.sqrt(np.mean(V**2))
    return float(spread / size) if size > 0 else 0.0
