"""Locomotion: mean speed ū, mean input power P̄, travelling-wave speed, and settledness (drift per period).

Units are nondimensional: velocities in foil lengths per heave period, power in the paper's units of
y_t(0, t) B kappa_s(0, t). Every mean comes with its drift per period over the window, the least-squares slope
of the one-period means against the period index, so that slowly settling runs (small mu_f: the net
horizontal force is of order mu_f and the speed rises for hundreds of periods) can be told from steady ones.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import xarray as xr

from .periodicity import periodicity, stroboscopic
from .vibration import _period_segments, vibration_amplitude
from .window import _check_dataset, _positive, _whole_period_samples, free_end, trailing, window_bounds

__all__ = [
    "Mean",
    "mean_speed",
    "mean_power",
    "period_means",
    "drift_per_period",
    "per_period",
    "WaveSpeed",
    "wave_speed",
    "body_frame",
    "Settledness",
    "settledness",
]


class Mean(NamedTuple):
    """A time average over the window and its drift.

    value : float
        The average over the whole window.
    drift : float
        Least-squares slope of the one-period averages against the period index (units of ``value`` per
        heave period); NaN when the window holds fewer than two whole periods.
    """

    value: float
    drift: float


def _trapezoid_mean(t: np.ndarray, f: np.ndarray) -> float:
    return float(np.trapezoid(f, t) / (t[-1] - t[0]))


def period_means(t: np.ndarray, f: np.ndarray, lo: float) -> np.ndarray:
    """One-period trapezoid averages of samples ``f(t)`` over [lo + m, lo + m + 1], m = 0, 1, ..."""
    return np.array([_trapezoid_mean(t[idx], f[idx]) for idx in _period_segments(t, lo)])


def drift_per_period(values) -> float:
    """Least-squares slope of a per-period sequence against its index (NaN for fewer than two values)."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return float("nan")
    m = np.arange(v.size, dtype=float)
    return float(np.polyfit(m, v, 1)[0])


def _windowed_mean(ds: xr.Dataset, periods, signal: np.ndarray) -> Mean:
    lo, _ = window_bounds(ds, periods)
    w = trailing(ds, periods)
    t = np.asarray(w.t.values, dtype=float)
    value = _trapezoid_mean(t, signal)
    return Mean(value, drift_per_period(period_means(t, signal, lo)))


def _space_mean_x_t(w: xr.Dataset) -> np.ndarray:
    s = np.asarray(w.s.values, dtype=float)
    x_t = np.asarray(w.x_t.transpose("t", "s").values, dtype=float)
    return np.trapezoid(x_t, s, axis=1) / (s[-1] - s[0])


def mean_speed(ds: xr.Dataset, periods=None) -> Mean:
    """Mean horizontal velocity ū: the space-time average of x_t(s, t) over the body and the window.

    Negative ū is leftward motion, leading edge first (the paper plots the speed -ū). Space average by the
    trapezoid rule over the nodes s, time average by the trapezoid rule over the window.
    """
    _check_dataset(ds, ("x_t",), dims=("t", "s"))
    w = trailing(ds, periods)
    return _windowed_mean(ds, periods, _space_mean_x_t(w))


def mean_power(ds: xr.Dataset, periods=None) -> Mean:
    """Mean input power P̄: time average (trapezoid) of ``ds.power`` over the window.

    ``power`` is y_t(0, t) B kappa_s(0, t), positive when the heave does work on the foil (with a pitching
    or pinned edge the edge's whole work, the clamp's torque included).
    """
    _check_dataset(ds, ("power",))
    w = trailing(ds, periods)
    return _windowed_mean(ds, periods, np.asarray(w.power.values, dtype=float))


def per_period(ds: xr.Dataset, quantity: str, periods=None) -> xr.DataArray:
    """One value per heave period over the window: how a measure settles with run length.

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory.
    quantity : {"speed", "power", "amplitude"}
        ``"speed"``: -ū of each period (space-time mean of -x_t, positive = leftward, as the paper plots);
        ``"power"``: P̄ of each period; ``"amplitude"``: half the peak-to-peak free-end displacement.
    periods : float, optional
        Window (default: the whole run, unlike the other functions, since this is for watching it settle).

    Returns
    -------
    xarray.DataArray
        Dim ``period``, coordinate ``t_end`` (end time of each period), periods counted from the window start.
    """
    if quantity not in ("speed", "power", "amplitude"):
        raise ValueError(f"quantity must be 'speed', 'power' or 'amplitude', got {quantity!r}")
    _check_dataset(ds)
    if periods is None:
        t = np.asarray(ds.t.values, dtype=float)
        periods = float(np.floor(t[-1] - t[0] + 1e-6))
    lo, _ = window_bounds(ds, periods)
    w = trailing(ds, periods)
    t = np.asarray(w.t.values, dtype=float)
    if quantity == "speed":
        _check_dataset(ds, ("x_t",), dims=("t", "s"))
        values = -period_means(t, _space_mean_x_t(w), lo)
        name, units = "-u_bar", "1"
    elif quantity == "power":
        _check_dataset(ds, ("power",))
        values = period_means(t, np.asarray(w.power.values, dtype=float), lo)
        name, units = "P_bar", "1"
    else:
        va = vibration_amplitude(ds, periods)
        values = 0.5 * (va.positive - va.negative)
        name, units = "A_v", "1"
    ends = lo + np.arange(1, values.size + 1)
    return xr.DataArray(
        values,
        dims="period",
        coords={"t_end": ("period", ends)},
        name=name,
        attrs={"long_name": f"{name} of each heave period", "units": units},
    )


class WaveSpeed(NamedTuple):
    """Travelling-wave diagnostics of the body shape in the frame of the leading edge.

    speed : float
        Phase speed c of the heave-frequency component of y along xi = x - X0(t), positive toward the free end
        (foil lengths per period); for a travelling wave y = F(xi - c t) the contours of y(xi, t) are
        straight lines of slope c. Equal to the wavelength, since the frequency is 1.
    straightness : float
        RMS deviation (radians) of that component's phase from the fitted straight line: 0 for straight
        contours.
    xi : ndarray
        Stations along the body used in the fit.
    phase : ndarray
        Unwrapped phase of the heave-frequency component at ``xi`` (radians).
    """

    speed: float
    straightness: float
    xi: np.ndarray
    phase: np.ndarray


def body_frame(ds: xr.Dataset, periods=None, stations: int = 101, xi_range: tuple[float, float] = (0.0, 1.0)):
    """y(xi, t) on fixed stations xi = x - X0(t) (the leading-edge frame), over the window's whole periods.

    The field whose contours show the travelling wave (fig:SwimMode(d)). At every saved time, s(xi) and
    then y(s) are cubic splines along the body; the window's first sample (repeating the last one's
    phase) is left out.

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory with ``x`` and ``y``.
    periods : float, optional
        Window (default: the second half of the run).
    stations : int
        Number of xi stations.
    xi_range : (float, float)
        Range of xi as fractions of the shortest horizontal extent of the body in the window.

    Returns
    -------
    xarray.DataArray
        ``y`` with dims (t, xi), foil lengths.
    """
    _check_dataset(ds, ("x", "y"), dims=("t", "s"))
    lo_f, hi_f = (float(v) for v in xi_range)
    if not 0 <= lo_f < hi_f <= 1:
        raise ValueError(f"xi_range must satisfy 0 <= lo < hi <= 1, got {xi_range!r}")
    if isinstance(stations, bool) or not isinstance(stations, (int, np.integer)) or stations < 2:
        raise ValueError(f"stations must be an integer >= 2, got {stations!r}")
    w = trailing(ds, periods)
    t = np.asarray(w.t.values, dtype=float)
    M = _whole_period_samples(t, periods)
    x = np.asarray(w.x.transpose("t", "s").values, dtype=float)[-M:]
    y = np.asarray(w.y.transpose("t", "s").values, dtype=float)[-M:]
    s = np.asarray(w.s.values, dtype=float)
    xi = x - x[:, :1]
    if np.any(np.diff(xi, axis=1) <= 0):
        raise ValueError("ds: the body folds back (x not increasing along s), xi is not a coordinate")
    extent = float(np.min(xi[:, -1]))
    grid = np.linspace(lo_f * extent, hi_f * extent, int(stations))
    from scipy.interpolate import CubicSpline  # here: scipy.interpolate costs most of a second to import

    field = np.empty((M, grid.size))
    for k in range(M):
        field[k] = CubicSpline(s, y[k])(CubicSpline(xi[k], s)(grid))
    return xr.DataArray(
        field,
        dims=("t", "xi"),
        coords={"t": t[-M:], "xi": grid},
        name="y",
        attrs={"long_name": "vertical position at distance xi behind the leading edge", "units": "1"},
    )


def wave_speed(
    ds: xr.Dataset, periods=None, xi_range: tuple[float, float] = (0.3, 0.9), stations: int = 61
) -> WaveSpeed:
    """Speed of the travelling wave along the body, from the contours of y(xi, t), xi = x(s, t) - X0(t).

    The heave-frequency Fourier component Y(xi) of the :func:`body_frame` field over the window's whole
    periods is taken; a straight contour pattern y = F(xi - c t) makes arg Y(xi) = const - 2π xi / c, so c
    follows from a linear fit of the phase over ``xi_range`` (away from the leading-edge boundary layer and
    the free end).

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory with ``x`` and ``y``.
    periods : float, optional
        Window (default: the second half of the run).
    xi_range : (float, float)
        Fitted range of xi, as fractions of the shortest horizontal extent of the body in the window.
    stations : int
        Number of xi stations.
    """
    field = body_frame(ds, periods, stations, xi_range)
    t = field.t.values
    Y = np.exp(-2j * np.pi * t) @ field.values
    grid = field.xi.values
    phase = np.unwrap(np.angle(Y))
    slope, intercept = np.polyfit(grid, phase, 1)
    resid = phase - (slope * grid + intercept)
    speed = -2 * np.pi / slope if slope != 0 else float("inf")
    return WaveSpeed(float(speed), float(np.sqrt(np.mean(resid**2))), grid, phase)


class Settledness(NamedTuple):
    """Relative drift per heave period of every periodic measure over the window (NaN where not defined).

    steady : bool
        True when every defined drift, accumulated over the window, stays below ``rtol`` of its scale.
    speed, power, amplitude : float
        Drift per period of ū, P̄ and A_v, each divided by its scale (|value|, floored at ``rtol`` times the
        motion's own scale so that a vanishing mean does not make its drift look huge).
    stroboscopic : float
        Largest drift per period of the stroboscopic points within each phase class of the detected period
        (1 when not periodic), relative to the motion's scale.
    window : float
        Window length in periods (the protocol the numbers come from).
    """

    steady: bool
    speed: float
    power: float
    amplitude: float
    stroboscopic: float
    window: float


def _block_drift(per_period: np.ndarray, N: int) -> float:
    """Drift per period of a per-period sequence from its N-period block means (exact zero for period N)."""
    blocks = per_period.size // N
    if blocks < 2:
        return float("nan")
    means = per_period[: blocks * N].reshape(blocks, N).mean(axis=1)
    return drift_per_period(means) / N


def settledness(ds: xr.Dataset, periods=None, rtol: float = 1e-2) -> Settledness:
    """Drift per period of ū, P̄, A_v and the stroboscopic map over the window, and whether the run is steady.

    The state's period N is detected first (:func:`periodicity`; N = 1 if not periodic) and each measure's
    one-period values are averaged over blocks of N periods before the slope is fitted, so a settled
    period-N orbit has zero drift. A measure counts as steady when |drift| times the window length is below
    ``rtol`` times its scale, i.e. it changes by less than a fraction ``rtol`` across the window. For a
    non-periodic state, "steady" means only that no trend is visible above that level.
    """
    rtol = _positive("rtol", rtol)
    lo, hi = window_bounds(ds, periods)
    length = hi - lo
    w = trailing(ds, periods)
    t = np.asarray(w.t.values, dtype=float)
    end = free_end(w)
    N = 1
    if "y_t" in ds:
        try:
            N = periodicity(ds, periods).period or 1
        except ValueError:
            N = 1

    def relative(signal: np.ndarray, floor: float) -> float:
        value = _trapezoid_mean(t, signal)
        drift = _block_drift(period_means(t, signal, lo), N)
        return abs(drift) / max(abs(value), rtol * floor, 1e-300)

    velocity_scale = float(np.sqrt(np.mean(np.asarray(end.y_t.values) ** 2))) if "y_t" in end else 1.0
    speed = relative(_space_mean_x_t(w), velocity_scale) if "x_t" in ds else float("nan")
    if "power" in ds:
        p = np.asarray(w.power.values, dtype=float)
        power = relative(p, float(np.sqrt(np.mean(p**2))))
    else:
        power = float("nan")
    va = vibration_amplitude(ds, periods)
    amplitude = abs(_block_drift(0.5 * (va.positive - va.negative), N)) / max(va.amplitude, 1e-300)
    strobe = float("nan")
    if "y_t" in ds:
        _, P, scale = stroboscopic(ds, periods)
        P = P / scale
        slopes = [
            np.max(np.abs(np.polyfit(np.arange(P[r::N].shape[0]) * N, P[r::N], 1)[0]))
            for r in range(N)
            if P[r::N].shape[0] >= 2
        ]
        strobe = float(max(slopes)) if slopes else float("nan")
    drifts = np.array([speed, power, amplitude, strobe])
    defined = drifts[np.isfinite(drifts)]
    steady = bool(np.all(defined * length < rtol)) if defined.size else False
    return Settledness(steady, speed, power, amplitude, strobe, float(length))
