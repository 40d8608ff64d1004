"""Total versions of the analysis functions that the cube reductions, the figures and the fits need.

The numerics live in the other modules of :mod:`foilsweep.analysis`; these wrappers only make the answers
total (a finite value and a flag instead of an exception on a tiny or failed grid, plain dicts for JSON).
Moved here from ``foilsweep.figures.derived``, which re-exports them.
"""

from __future__ import annotations

import numpy as np

from .boundary_layer import collapse_metric, shape_derivatives
from .scaling import fit_power_law
from .vibration import resonance_peaks, signal_spectrum

__all__ = [
    "amplitude_spectrum",
    "x_derivatives",
    "powerlaw_fit",
    "log_peaks",
    "nearest_peak",
    "collapse_spread",
]


def amplitude_spectrum(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-sided spectrum amplitude |f^| of uniformly sampled y(t) with its mean removed, frequency in heave
    frequencies (``analysis.signal_spectrum``): A sin(2π f t) over whole periods peaks at height A."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.size < 4:
        raise ValueError("need at least 4 samples for a spectrum")
    span = t[-1] - t[0]
    if round(span) >= 1 and abs(span - round(span)) < 1e-9 * max(1.0, span):
        # samples from t0 to t0 + N periods inclusive repeat the first phase at the end; drop it so the
        # window is exactly N periods and a periodic signal has no leakage
        t, y = t[:-1], y[:-1]
    return signal_spectrum(t, y - y.mean())


def x_derivatives(s, x, y) -> dict[int, np.ndarray]:
    """d_x y and d_x^4 y along a shape given at uniform arclength nodes s (``analysis.shape_derivatives``)."""
    d = shape_derivatives(s, x, y)
    return {1: d.y_x, 2: d.y_xx, 3: d.y_xxx, 4: d.y_xxxx}


def powerlaw_fit(x, y, level: float = 0.95) -> dict:
    """``analysis.fit_power_law`` on the positive finite pairs, as a dict (exponent, interval, prefactor,
    points); NaN exponent when fewer than two points remain."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    n = int(np.count_nonzero(keep))
    if n < 2 or np.unique(x[keep]).size < 2:
        return dict(exponent=float("nan"), interval=[float("nan")] * 2, prefactor=float("nan"), points=n)
    fit = fit_power_law(x[keep], y[keep], confidence=level)
    return dict(
        exponent=float(fit.exponent),
        interval=[float(v) for v in fit.interval],
        prefactor=float(fit.prefactor),
        points=int(fit.n),
    )


def log_peaks(B, amplitude) -> list[dict]:
    """Resonance peaks of amplitude(B) refined in log B (``analysis.resonance_peaks``), decreasing B.

    Interior maxima come back with ``edge=False``; if there is none, the grid maximum with ``edge=True``,
    so the caller always gets a finite number and knows whether it is a resolved peak.
    """
    B = np.asarray(B, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    ok = np.isfinite(a) & (B > 0)
    if not ok.any():
        return []
    if ok.sum() >= 3:
        peaks = resonance_peaks(B[ok], a[ok])
        if peaks.B.size:
            return [
                dict(B=float(b), amplitude=float(v), edge=False)
                for b, v in zip(peaks.B, peaks.amplitude, strict=True)
            ]
    i = int(np.argmax(np.where(ok, a, -np.inf)))
    return [dict(B=float(B[i]), amplitude=float(a[i]), edge=True)]


def nearest_peak(peaks: list[dict], target: float, factor: float = 2.5) -> dict | None:
    """The peak closest to ``target`` in log B, if within a factor ``factor`` of it."""
    best = None
    for peak in peaks:
        distance = abs(np.log(peak["B"] / target))
        if distance <= np.log(factor) and (best is None or distance < best[0]):
            best = (distance, peak)
    return None if best is None else best[1]


def collapse_spread(curves: list[tuple[np.ndarray, np.ndarray]], xi_max: float) -> float:
    """How well curves g_k(xi) collapse on [0, xi_max] (``analysis.collapse_metric``: RMS spread over RMS
    value, 0 = perfect); NaN when there are fewer than two curves or their ranges do not overlap."""
    if len(curves) < 2:
        return float("nan")
    try:
        return collapse_metric(curves, x_range=(0.0, xi_max))
    except ValueError:
        return float("nan")
