"""Time windows and body points of a trajectory: the free end, the leading edge, the analysed periods.

Every analysis function takes a trajectory ``xarray.Dataset`` shaped as in ``docs/trajectory.md`` (coordinates
``t`` and ``s``; heave period 1) and an optional ``periods`` argument that selects the window it analyses:
the last ``periods`` heave periods of the run, or by default (``periods=None``) the second half of the run,
rounded down to whole periods. The window is closed: it holds ``periods * samples_per_period + 1`` samples,
from ``t_end - periods`` to ``t_end``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = [
    "free_end",
    "leading_edge",
    "trailing",
    "samples_per_period",
    "values_at",
    "window_bounds",
    "protocol",
]

# Saved times are multiples of dt * save_every accumulated in floating point; treat times closer than this
# fraction of a sample spacing as equal.
_TIME_TOL = 1e-6


def _check_dataset(ds, variables=(), dims=("t",)) -> None:
    if not isinstance(ds, xr.Dataset):
        raise ValueError(f"ds must be an xarray.Dataset, got {type(ds).__name__}")
    for dim in dims:
        if dim not in ds.dims:
            raise ValueError(f"ds has no dimension {dim!r} (dims: {tuple(ds.dims)})")
    missing = [v for v in variables if v not in ds.variables]
    if missing:
        raise ValueError(f"ds lacks variable(s) {missing} needed here")
    if "t" in dims and ds.sizes["t"] < 2:
        raise ValueError("ds must hold at least two saved times")


def _time_step(t: np.ndarray) -> float:
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("ds.t must be strictly increasing")
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > 1e-6 * h + 1e-12:
        raise ValueError("ds.t must be uniformly spaced (one saved sample every save_every steps)")
    return h


def samples_per_period(ds: xr.Dataset) -> int:
    """Saved samples per heave period: ``steps_per_period / save_every`` from the attributes, else 1/dt.

    Raises ValueError if the saved spacing does not divide the period (the analysis assumes it does).
    """
    _check_dataset(ds)
    attrs = ds.attrs
    if "steps_per_period" in attrs and "save_every" in attrs:
        spp, every = int(attrs["steps_per_period"]), int(attrs["save_every"])
        if every < 1 or spp % every:
            raise ValueError(f"ds.attrs: save_every={every} does not divide steps_per_period={spp}")
        return spp // every
    h = _time_step(np.asarray(ds.t.values, dtype=float))
    m = round(1.0 / h)
    if m < 1 or abs(m * h - 1.0) > 1e-6:
        raise ValueError(f"ds.t spacing {h} does not divide the heave period 1")
    return m


def _positive(name: str, value) -> float:
    """``value`` as a positive finite float, else ValueError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return v


def _check_periods(periods, name: str = "periods") -> float | None:
    if periods is None:
        return None
    try:
        p = float(periods)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a positive number of heave periods or None, got {periods!r}"
        ) from None
    if not np.isfinite(p) or p <= 0:
        raise ValueError(f"{name} must be a positive number of heave periods or None, got {periods!r}")
    return p


def _whole_period_samples(t: np.ndarray, periods=None) -> int:
    """Number M of trailing samples spanning the window's whole periods, each phase once.

    The last M samples cover (t_end - whole, t_end]: for a closed window the first sample, which repeats
    the last one's phase, is left out; a restarted segment (first saved time one spacing after its start)
    has exactly these samples.
    """
    h = _time_step(t)
    whole = np.floor(t[-1] - t[0] + h + _TIME_TOL * h)
    M = int(round(whole / h))
    if whole < 1 or M < 2:
        raise ValueError(f"periods={periods!r}: the window must hold at least one whole heave period")
    return M


def window_bounds(ds: xr.Dataset, periods=None) -> tuple[float, float]:
    """(t_lo, t_end) of the analysed window: the last ``periods`` periods, default the second half of the run.

    With ``periods=None`` the window is the last floor(duration / 2) whole periods (at least one period when
    the run is at least one period long, else the whole run). ``periods`` may exceed the saved duration by
    one sample spacing: a run continued with ``restart=`` does not repeat its start time, so its P periods
    span P - dt_save; the window then lacks only its first sample.
    """
    _check_dataset(ds)
    t = np.asarray(ds.t.values, dtype=float)
    h = _time_step(t)
    duration = t[-1] - t[0]
    p = _check_periods(periods)
    if p is None:
        p = np.floor(duration / 2 + _TIME_TOL)
        if p < 1:
            p = min(1.0, duration)
    if p > duration + h * (1 + _TIME_TOL):
        raise ValueError(f"periods={periods!r} exceeds the run's duration {duration:.6g}")
    return float(t[-1] - p), float(t[-1])


def trailing(ds: xr.Dataset, periods=None) -> xr.Dataset:
    """``ds`` restricted to its last ``periods`` heave periods (closed window, both ends included).

    For a segment continued with ``restart=`` whose whole length is asked for, the window's first time is
    not saved and the window starts at the first saved time.

    Parameters
    ----------
    ds : xarray.Dataset
        A trajectory (coordinate ``t``).
    periods : float, optional
        Length of the window in heave periods. Default: all but the first half of the run, i.e. the last
        floor(duration / 2) whole periods.

    Returns
    -------
    xarray.Dataset
        ``ds.isel(t=...)`` over ``t_end - periods <= t <= t_end``; attribute ``analysis_window`` records
        (t_lo, t_end).
    """
    lo, hi = window_bounds(ds, periods)
    t = np.asarray(ds.t.values, dtype=float)
    h = _time_step(t)
    keep = np.nonzero(t >= lo - _TIME_TOL * h)[0]
    out = ds.isel(t=slice(int(keep[0]), None))
    out.attrs = dict(ds.attrs, analysis_window=(lo, hi))
    return out


def free_end(ds: xr.Dataset) -> xr.Dataset:
    """The free end s = 1 of the foil: variables ``y``, ``y_t`` (and ``x``, ``x_t`` when present), dim ``t``.

    Units: lengths in foil lengths, velocities in foil lengths per heave period.
    """
    _check_dataset(ds, ("y",), dims=("t", "s"))
    names = [v for v in ("x", "y", "x_t", "y_t") if v in ds.data_vars]
    return ds[names].isel(s=-1)


def leading_edge(ds: xr.Dataset, periods=None, recentre: bool = False) -> xr.Dataset:
    """Leading-edge trajectory over the window: ``x`` (= X0(t)), ``y`` (= A sin 2πt), dim ``t``.

    With ``recentre=True`` the mean drift is removed: ``x`` becomes X0(t) - X0(t_lo) - ū_0 (t - t_lo), where
    ū_0 is the mean leading-edge velocity over the window, (X0(t_end) - X0(t_lo)) / (t_end - t_lo), so a
    locomoting foil's path closes on itself (fig:SwimMode's re-centred paths).
    """
    _check_dataset(ds, ("x", "y"), dims=("t", "s"))
    w = trailing(ds, periods)
    out = w[["x", "y"]].isel(s=0)
    if recentre:
        t = out.t.values
        x = out.x.values
        drift = (x[-1] - x[0]) / (t[-1] - t[0])
        out = out.assign(x=out.x.copy(data=x - x[0] - drift * (t - t[0])))
        out.x.attrs.update(long_name="leading-edge position relative to its mean drift", units="1")
        out.attrs["mean_velocity"] = float(drift)
    return out


def values_at(da: xr.DataArray, times) -> np.ndarray:
    """Values of a DataArray along ``t`` at the given times: exact samples where saved, else cubic spline.

    Saved times within 1e-6 of a sample spacing of a requested time are taken as that sample; otherwise the
    whole series is interpolated with a not-a-knot cubic spline (error O(h^4) in the sample spacing h).
    """
    t = np.asarray(da.t.values, dtype=float)
    h = _time_step(t)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if times.size and (times.min() < t[0] - _TIME_TOL * h or times.max() > t[-1] + _TIME_TOL * h):
        raise ValueError("times lie outside the saved times")
    values = np.asarray(da.transpose("t", ...).values, dtype=float)
    idx = np.rint((times - t[0]) / h).astype(int)
    idx = np.clip(idx, 0, t.size - 1)
    if np.all(np.abs(t[idx] - times) <= _TIME_TOL * h):
        return values[idx]
    from scipy.interpolate import CubicSpline  # here: scipy.interpolate costs most of a second to import

    return CubicSpline(t, values, axis=0)(times)


def protocol(ds: xr.Dataset, periods=None) -> dict:
    """The protocol a number comes from: run length, analysed window and numerics, for figure captions.

    Returns a dict with ``t_start``, ``t_end``, ``periods_simulated`` (t_end - t_start of this Dataset, or
    the ``periods`` attribute if present), ``window`` (t_lo, t_end), ``window_periods``, ``n``,
    ``steps_per_period``, ``save_every`` and ``samples_per_period``.
    """
    lo, hi = window_bounds(ds, periods)
    t = np.asarray(ds.t.values, dtype=float)
    attrs = ds.attrs
    return {
        "t_start": float(attrs.get("t_start", t[0])),
        "t_end": float(t[-1]),
        "periods_simulated": float(attrs.get("periods", t[-1] - t[0])),
        "window": (lo, hi),
        "window_periods": hi - lo,
        "n": int(attrs["n"]) if "n" in attrs else ds.sizes.get("s", 0) - 1,
        "steps_per_period": attrs.get("steps_per_period"),
        "save_every": attrs.get("save_every"),
        "samples_per_period": samples_per_period(ds),
    }
