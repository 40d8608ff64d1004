"""Free-end vibration: amplitude A_v per period, spectra, and resonance peaks of A_v(B).

All quantities are nondimensional: displacements in foil lengths, time in heave periods, frequency in heave
frequencies (1 = the heave).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import xarray as xr

from .. import linear
from .window import _check_dataset, _time_step, _whole_period_samples, free_end, trailing, window_bounds

__all__ = [
    "VibrationAmplitude",
    "vibration_amplitude",
    "spectrum",
    "signal_spectrum",
    "Peaks",
    "resonance_peaks",
    "linear_resonances",
]


class VibrationAmplitude(NamedTuple):
    """Free-end vibration amplitude over the window.

    positive : ndarray
        Per analysed period, the largest free-end displacement y(1, t) in that period (foil lengths).
    negative : ndarray
        Per analysed period, the smallest (most negative) y(1, t) in that period.
    amplitude : float
        A_v, the mean over the periods of (positive - negative) / 2: for a symmetric period-1 state the
        amplitude of the tip motion, the quantity of the resonance curves (fig:resonancemu, fig:resonanceA).
    """

    positive: np.ndarray
    negative: np.ndarray
    amplitude: float


def _period_segments(t: np.ndarray, lo: float) -> list[np.ndarray]:
    """Index arrays of the samples in each whole period [lo + m, lo + m + 1] (closed) of the window."""
    h = _time_step(t)
    count = int(np.floor((t[-1] - lo) + 1e-6))
    segments = []
    for m in range(count):
        a, b = lo + m, lo + m + 1
        segments.append(np.nonzero((t >= a - 1e-6 * h) & (t <= b + 1e-6 * h))[0])
    return segments


def _refined_extremum(y: np.ndarray, i: int, sign: float, first: int, last: int) -> float:
    """Value at a discrete extremum refined by the parabola through it and its two neighbours.

    The vertex is kept inside the segment [first, last] (sample indices): at a segment end the extreme of
    the segment is the end sample itself unless the parabola's vertex lies inward.
    """
    if i <= 0 or i >= y.size - 1:
        return float(y[i])
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    curv = ym - 2 * y0 + yp
    if sign * curv >= 0:  # not a strict extremum of the parabola (flat or wrong way): keep the sample
        return float(y0)
    delta = 0.5 * (ym - yp) / curv
    lo = 0.0 if i == first else -1.0
    hi = 0.0 if i == last else 1.0
    delta = float(np.clip(delta, lo, hi))
    return float(y0 - 0.5 * (ym - yp) * delta + 0.5 * curv * delta**2)


def vibration_amplitude(ds: xr.Dataset, periods=None) -> VibrationAmplitude:
    """Positive and negative extremes of the free-end displacement in each period of the window, and A_v.

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory with ``y``.
    periods : float, optional
        Window (default: the second half of the run). Periods are counted from the window's start, so each
        of the floor(window length) segments is one whole heave period.

    Returns
    -------
    VibrationAmplitude
        Extremes refined between samples by a parabola through the three samples around the discrete one.
        For a segment continued with ``restart=`` analysed over its whole length, the first period lacks
        its start time (not saved), so an extreme falling exactly there is slightly underestimated.
    """
    _check_dataset(ds, ("y",), dims=("t", "s"))
    lo, _ = window_bounds(ds, periods)
    full = free_end(ds)
    t = np.asarray(full.t.values, dtype=float)
    y = np.asarray(full.y.values, dtype=float)
    segs = _period_segments(t, lo)
    if not segs:
        raise ValueError(f"periods={periods!r}: the window must hold at least one whole heave period")
    pos = np.array([_refined_extremum(y, int(i[np.argmax(y[i])]), 1.0, int(i[0]), int(i[-1])) for i in segs])
    neg = np.array([_refined_extremum(y, int(i[np.argmin(y[i])]), -1.0, int(i[0]), int(i[-1])) for i in segs])
    return VibrationAmplitude(pos, neg, float(np.mean(0.5 * (pos - neg))))


def spectrum(
    ds: xr.Dataset, periods=None, kind: str = "amplitude", variable: str = "y"
) -> tuple[np.ndarray, np.ndarray]:
    """Spectrum of the free-end displacement over the window.

    The window's last samples over a whole number of periods (its first sample, which repeats the phase
    of the last, left out) are transformed without tapering, so a component at an integer multiple of
    1/(window length) falls on one frequency bin exactly.

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory.
    periods : float, optional
        Window (default: the second half of the run).
    kind : {"amplitude", "psd"}
        ``"amplitude"``: one-sided amplitude |f^| (a component a sin(2π f t) shows as a at f), foil lengths.
        ``"psd"``: one-sided power spectral density, foil lengths² per heave frequency (its sum times the
        bin width is the mean square of the signal).
    variable : str
        Free-end variable, ``"y"`` (default) or ``"y_t"``, ``"x"``, ``"x_t"``.

    Returns
    -------
    (frequency, values) : tuple of ndarray
        Frequency in heave frequencies (0, 1/T, 2/T, ...), and |f^| or the PSD.
    """
    _check_kind(kind)
    _check_dataset(ds, (variable,), dims=("t", "s"))
    w = free_end(trailing(ds, periods))
    t = np.asarray(w.t.values, dtype=float)
    M = _whole_period_samples(t, periods)
    return signal_spectrum(t[-M:], np.asarray(w[variable].values, dtype=float)[-M:], kind)


def _check_kind(kind: str) -> None:
    if kind not in ("amplitude", "psd"):
        raise ValueError(f"kind must be 'amplitude' or 'psd', got {kind!r}")


def signal_spectrum(t, f, kind: str = "amplitude") -> tuple[np.ndarray, np.ndarray]:
    """One-sided spectrum of samples ``f`` at uniform times ``t`` (untapered, untrimmed), as :func:`spectrum`.

    For an exactly periodic comparison (e.g. the linear model's tip for fig:lincomp) pass samples spanning a
    whole number of periods without repeating the first phase at the end.
    """
    _check_kind(kind)
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if t.ndim != 1 or f.shape != t.shape or t.size < 2:
        raise ValueError("t and f must be 1-D arrays of the same length >= 2")
    h = _time_step(t)
    M = f.size
    X = np.fft.rfft(f)
    freq = np.fft.rfftfreq(M, d=h)
    one_sided = np.full(freq.size, 2.0)
    one_sided[0] = 1.0
    if M % 2 == 0:
        one_sided[-1] = 1.0
    if kind == "amplitude":
        return freq, one_sided * np.abs(X) / M
    return freq, one_sided * np.abs(X) ** 2 * h / M


class Peaks(NamedTuple):
    """Resonance peaks of A_v(B), ordered by decreasing B (so entry 0 is the first-mode resonance).

    B : ndarray
        Refined peak rigidities.
    amplitude : ndarray
        Refined peak amplitudes.
    index : ndarray
        Index of the grid point at each discrete maximum.
    """

    B: np.ndarray
    amplitude: np.ndarray
    index: np.ndarray


def resonance_peaks(B, amplitude, log: bool = True, prominence: float = 0.0) -> Peaks:
    """Local maxima of a resonance curve A_v(B) with sub-grid refinement.

    Each interior discrete maximum is refined by the parabola through it and its two neighbours, in log B
    (``log=True``, right for log-spaced sweeps; exact for a peak that is quadratic in log B) or in B.
    Points with non-finite amplitude (failed runs) are dropped first; maxima at the ends of the grid are not
    peaks.

    Parameters
    ----------
    B : array_like
        Rigidities (any order; > 0).
    amplitude : array_like
        A_v at each B.
    log : bool
        Refine in log B (default) or in B.
    prominence : float
        Minimum prominence (same units as ``amplitude``) for a maximum to count; 0 keeps every maximum.

    Returns
    -------
    Peaks
        See :class:`Peaks`; compare ``Peaks.B`` with :func:`linear_resonances`.
    """
    B = np.asarray(B, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if B.ndim != 1 or a.shape != B.shape:
        raise ValueError("B and amplitude must be 1-D arrays of the same length")
    if np.any(~np.isfinite(B)) or (log and np.any(B <= 0)):
        raise ValueError("B must be finite (and positive when log=True)")
    ok = np.isfinite(a)
    order = np.argsort(B[ok])
    idx_all = np.nonzero(ok)[0][order]
    Bs, As = B[idx_all], a[idx_all]
    if np.any(np.diff(Bs) <= 0):
        raise ValueError("B must not repeat")
    u = np.log(Bs) if log else Bs
    from scipy.signal import find_peaks  # here: scipy.signal (and scipy.stats) cost a second at import

    found, _ = find_peaks(As, prominence=prominence if prominence > 0 else None)
    Bp, Ap = [], []
    for i in found:
        u0, u1, u2 = u[i - 1], u[i], u[i + 1]
        a0, a1, a2 = As[i - 1], As[i], As[i + 1]
        # vertex of the interpolating parabola through three (possibly unevenly spaced) points
        d01, d12 = (a1 - a0) / (u1 - u0), (a2 - a1) / (u2 - u1)
        c2 = (d12 - d01) / (u2 - u0)
        if c2 >= 0:
            uv, av = u1, a1
        else:
            c1 = d01 - c2 * (u0 + u1)
            uv = -c1 / (2 * c2)
            uv = float(np.clip(uv, u0, u2))
            av = a0 + d01 * (uv - u0) + c2 * (uv - u0) * (uv - u1)
        Bp.append(np.exp(uv) if log else uv)
        Ap.append(av)
    order = np.argsort(Bp)[::-1]
    return Peaks(np.array(Bp)[order], np.array(Ap)[order], idx_all[found][order])


def linear_resonances(k: int) -> np.ndarray:
    """The linear (mu = 0, small A) resonant rigidities B_i = 4π²/omega_i⁴, i = 1..k, decreasing."""
    return linear.resonant_B(k)
