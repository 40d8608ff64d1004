"""Small reductions the figures and the workflow's fits share: spectra, x-derivatives, power laws, peaks.

These stand in until (or beside) ``foilsweep.analysis``; each is short and tested in tests/test_figures.py.
"""

from __future__ import annotations

import numpy as np
from scipy import stats


def amplitude_spectrum(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-sided spectrum amplitude |f^| of a uniformly sampled signal, frequency in heave frequencies.

    The mean is removed; a pure A sin(2π f t) over whole periods gives a peak of height A at f.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 4:
        raise ValueError("need at least 4 samples for a spectrum")
    dt = float(np.mean(np.diff(t)))
    coefficients = np.fft.rfft(y - y.mean())
    amplitude = 2.0 * np.abs(coefficients) / y.size
    return np.fft.rfftfreq(y.size, dt), amplitude


def x_derivatives(x: np.ndarray, y: np.ndarray, orders=(1, 4)) -> dict[int, np.ndarray]:
    """Derivatives d^k y / dx^k along a shape given at (non-uniform, increasing) x by repeated
    second-order finite differences; returns {k: array} for the requested orders."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must increase along the body to take derivatives with respect to x")
    out = {}
    current = y
    for k in range(1, max(orders) + 1):
        current = np.gradient(current, x, edge_order=2)
        if k in orders:
            out[k] = current
    return out


def powerlaw_fit(x, y, level: float = 0.95) -> dict:
    """Least-squares fit of log y = a log x + c; returns exponent a, its ``level`` confidence interval,
    prefactor e^c and the number of points. Non-positive or non-finite points are left out."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = np.log(x[keep]), np.log(y[keep])
    n = int(x.size)
    if n < 2:
        return dict(exponent=float("nan"), interval=[float("nan")] * 2, prefactor=float("nan"), points=n)
    fit = stats.linregress(x, y)
    if n > 2:
        half = float(stats.t.ppf(0.5 + level / 2, n - 2) * fit.stderr)
    else:
        half = float("nan")
    return dict(
        exponent=float(fit.slope),
        interval=[float(fit.slope - half), float(fit.slope + half)],
        prefactor=float(np.exp(fit.intercept)),
        points=n,
    )


def log_peaks(B, amplitude) -> list[dict]:
    """Local maxima of amplitude(B) on a (log-spaced) grid, refined by a parabola in log B.

    Interior maxima come back with ``edge=False``; if there is none, the grid maximum with ``edge=True``,
    so the caller always gets a finite number and knows whether it is a resolved peak.
    """
    B = np.asarray(B, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    order = np.argsort(B)
    B, a = B[order], a[order]
    ok = np.isfinite(a) & (B > 0)
    B, a = B[ok], a[ok]
    if B.size == 0:
        return []
    u = np.log(B)
    peaks = []
    for i in range(1, B.size - 1):
        if a[i] > a[i - 1] and a[i] >= a[i + 1]:
            u0, u1, u2 = u[i - 1 : i + 2]
            a0, a1, a2 = a[i - 1 : i + 2]
            # vertex of the parabola through the three points (non-uniform spacing)
            denom = (u0 - u1) * (u0 - u2) * (u1 - u2)
            pa = (u2 * (a1 - a0) + u1 * (a0 - a2) + u0 * (a2 - a1)) / denom
            pb = (u2**2 * (a0 - a1) + u1**2 * (a2 - a0) + u0**2 * (a1 - a2)) / denom
            vertex = -pb / (2 * pa) if pa < 0 else u1
            vertex = float(np.clip(vertex, u0, u2))
            peaks.append(dict(B=float(np.exp(vertex)), amplitude=float(a1), edge=False))
    if not peaks:
        i = int(np.argmax(a))
        peaks.append(dict(B=float(B[i]), amplitude=float(a[i]), edge=True))
    return peaks


def nearest_peak(peaks: list[dict], target: float, factor: float = 2.5) -> dict | None:
    """The peak closest to ``target`` in log B, if within a factor ``factor`` of it."""
    best = None
    for peak in peaks:
        distance = abs(np.log(peak["B"] / target))
        if distance <= np.log(factor) and (best is None or distance < best[0]):
            best = (distance, peak)
    return None if best is None else best[1]


def collapse_spread(curves: list[tuple[np.ndarray, np.ndarray]], xi_max: float, num: int = 64) -> float:
    """How well curves g_k(xi) collapse on [0, xi_max]: the mean over xi of their standard deviation,
    divided by the mean over xi of |their mean| (0 = perfect collapse). Each curve is interpolated onto a
    common grid; xi_max should lie inside every curve's range."""
    if len(curves) < 2:
        return float("nan")
    grid = np.linspace(0.0, xi_max, num)[1:]
    table = np.array([np.interp(grid, np.asarray(xi, float), np.asarray(g, float)) for xi, g in curves])
    scale = float(np.mean(np.abs(table.mean(axis=0))))
    if scale == 0:
        return float("nan")
    return float(np.mean(table.std(axis=0)) / scale)
