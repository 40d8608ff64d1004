"""Periodicity and symmetry of the long-time state, from the stroboscopic map of the free end.

The heave has period 1, so a settled state is periodic with an integer period N. We sample the free-end state
P_k = (y(1, k), y_t(1, k)) at the integer times k of the window (the stroboscopic map), normalise each
component by the motion's scale (half the range of that component over the window) and call the state
period N when every return |P_{k+N} - P_k| over the window is below ``rtol``, for the smallest such N.
Comparing consecutive returns, not each return with one reference orbit, keeps a slow residual transient
(drift of order delta per period, delta < rtol / N) from spoiling the classification; its size is reported
separately by :func:`foilsweep.analysis.settledness`. A residual transient just above ``rtol`` can also
pass by accident at some N (seen in a real run: N = 1 failing at 1.6e-3 while N = 4 passed at 8e-4; a
residual component of frequency nu passes wherever N nu is close to an integer). So the passing N are
tried in increasing order and N is accepted only if it returns at least 10 times better than every smaller
N, as a settled period-N orbit does; failing that, a proper divisor d of N returning within 10 times N's
mismatch is the period of a state still settling (reported with its own mismatch, above ``rtol``); else
the next passing N is tried, and the state is not periodic (0) when none is left.

The heave is odd under the half-period shift, y(0, t + 1/2) = -y(0, t), so the equations map a solution
y(s, t) to -y(s, t + 1/2). A period-N orbit is *symmetric* when it is its own image, i.e. when
y(t + 1/2 + j) = -y(t) for some integer shift j, 0 <= j < N. We test it for every N and every j from the
half-integer-time samples. Applying the symmetry twice gives y(t + 2j + 1) = y(t), so 2j + 1 must be a
multiple of N: an exactly symmetric orbit has odd N. An even-N orbit whose (y, y_t) phase portrait merely
looks symmetric (the paper's "symmetric period 6") is reported with ``symmetric=False`` and its symmetry
mismatch is available from :func:`symmetry_mismatch`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import xarray as xr

from .window import _TIME_TOL, _check_dataset, _positive, free_end, trailing, values_at

__all__ = ["Periodicity", "periodicity", "stroboscopic", "return_mismatch", "symmetry_mismatch"]

DEFAULT_MAX_PERIOD = 20
#: a genuine period N must return this many times better than every smaller N (see _period_from_returns)
SETTLING = 10.0


class Periodicity(NamedTuple):
    """Classification of the long-time state.

    period : int
        Smallest N (1..max_period) with every stroboscopic return within ``rtol``; 0 = not periodic.
    symmetric : bool
        Whether the orbit is invariant under y -> -y with the shift t -> t + 1/2 + j (False if not periodic).
    mismatch : float
        Largest relative return mismatch for the chosen N (above ``rtol`` only in the settling case below);
        if not periodic, the smallest mismatch over the N tested (how close the state came to being
        periodic).
    """

    period: int
    symmetric: bool
    mismatch: float


def _check_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _scale(values: np.ndarray) -> np.ndarray:
    """Half the range of each column; a motionless column gets the largest other scale (or 1)."""
    half = 0.5 * (np.max(values, axis=0) - np.min(values, axis=0))
    floor = np.max(half) if np.max(half) > 0 else 1.0
    return np.where(half > 1e-14 * floor, half, floor)


def stroboscopic(
    ds: xr.Dataset, periods=None, offset: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Free-end state at the times k + ``offset`` (k integer) inside the window.

    Returns
    -------
    times : ndarray, shape (M,)
    states : ndarray, shape (M, 2)
        Columns y(1, t) and y_t(1, t) (foil lengths, foil lengths per period).
    scale : ndarray, shape (2,)
        Half the range of y and y_t over all samples of the window (the normalisation of the mismatches).
    """
    _check_dataset(ds, ("y", "y_t"), dims=("t", "s"))
    end = free_end(trailing(ds, periods))
    t = end.t.values
    h = float(np.median(np.diff(t)))
    first = np.ceil(t[0] - offset - _TIME_TOL * h)
    last = np.floor(t[-1] - offset + _TIME_TOL * h)
    times = np.arange(first, last + 1) + offset
    states = np.column_stack([values_at(end.y, times), values_at(end.y_t, times)])
    samples = np.column_stack([end.y.values, end.y_t.values])
    return times, states, _scale(samples)


def _max_return(P: np.ndarray, N: int) -> float:
    return float(np.max(np.abs(P[N:] - P[:-N])))


def return_mismatch(ds: xr.Dataset, periods=None, max_period: int = DEFAULT_MAX_PERIOD) -> np.ndarray:
    """Largest relative stroboscopic return mismatch max_k |P_{k+N} - P_k| / scale for N = 1..max_period.

    Entries for N that the window cannot test (fewer than 2N + 1 integer times, i.e. two full repetitions)
    are NaN.
    """
    max_period = _check_int("max_period", max_period)
    _, P, scale = stroboscopic(ds, periods)
    P = P / scale
    out = np.full(max_period, np.nan)
    for N in range(1, max_period + 1):
        if P.shape[0] >= 2 * N + 1:
            out[N - 1] = _max_return(P, N)
    return out


def symmetry_mismatch(ds: xr.Dataset, period: int, periods=None) -> np.ndarray:
    """Relative mismatch max_k |P(k + 1/2 + j) + P(k)| / scale for each shift j = 0..period-1.

    Half-integer times are taken from the saved samples when the number of samples per period is even and
    by cubic-spline interpolation otherwise. Entries for shifts the window cannot test are NaN.
    """
    period = _check_int("period", period)
    t_int, P, scale = stroboscopic(ds, periods)
    t_half, Q, _ = stroboscopic(ds, periods, offset=0.5)
    P, Q = P / scale, Q / scale
    # align: Q index m such that t_half[m] = t_int[k] + 1/2 + j
    shift0 = int(round(t_int[0] + 0.5 - t_half[0])) if t_half.size else 0
    out = np.full(period, np.nan)
    for j in range(period):
        k = np.arange(P.shape[0])
        m = k + shift0 + j
        ok = (m >= 0) & (m < Q.shape[0])
        if np.count_nonzero(ok) >= period:
            out[j] = float(np.max(np.abs(Q[m[ok]] + P[k[ok]])))
    return out


def periodicity(
    ds: xr.Dataset, periods=None, max_period: int = DEFAULT_MAX_PERIOD, rtol: float = 1e-3
) -> Periodicity:
    """Classify the state over the window as period N (1..max_period) or not periodic, and its symmetry.

    Parameters
    ----------
    ds : xarray.Dataset
        Trajectory with ``y`` and ``y_t``.
    periods : float, optional
        Window: the last ``periods`` heave periods (default: the second half of the run). N can be detected
        only if the window holds two full repetitions (2N periods).
    max_period : int
        Largest period tested (default 20).
    rtol : float
        Tolerance on the returns, relative to the motion's scale (half range of y and of y_t).

    Returns
    -------
    Periodicity
        (period, symmetric, mismatch); period 0 means not periodic within ``max_period``.
    """
    max_period = _check_int("max_period", max_period)
    rtol = _positive("rtol", rtol)
    mism = return_mismatch(ds, periods, max_period)
    if not np.isfinite(mism[0]):
        raise ValueError(f"periods={periods!r}: the window must hold at least two whole heave periods")
    finite = np.isfinite(mism)
    best = float(np.min(mism[finite]))
    N = _period_from_returns(mism, rtol)
    if N == 0:
        return Periodicity(0, False, best)
    # symmetry cannot be resolved more finely than the orbit itself returns
    sym = symmetry_mismatch(ds, N, periods)
    symmetric = bool(np.any(sym < max(rtol, 2 * mism[N - 1])))
    return Periodicity(N, symmetric, float(mism[N - 1]))


def _period_from_returns(mism: np.ndarray, rtol: float) -> int:
    """The period from the return mismatches m_N (NaN = not testable), or 0 if not periodic.

    The passing N (m_N < ``rtol``) are tried in increasing order. N is the period when it returns SETTLING
    times better than every smaller N, as a settled period-N orbit does. Otherwise its pass may be an
    accident of a residual component nearly commensurate with N; if a proper divisor d of N returns within
    a factor SETTLING of m_N (and itself passes the same test against the N < d), d is the period of a
    state still settling, reported with its own mismatch, which may exceed ``rtol``. Else the next passing
    N is tried.
    """

    def clean(n: int, m: float) -> bool:
        smaller = mism[: n - 1]
        smaller = smaller[np.isfinite(smaller)]
        return smaller.size == 0 or bool(np.min(smaller) >= SETTLING * m)

    with np.errstate(invalid="ignore"):
        passing = np.nonzero(np.isfinite(mism) & (mism < rtol))[0] + 1
    for n in passing:
        m = mism[n - 1]
        if clean(n, m):
            return int(n)
        for d in range(1, n):
            if n % d == 0 and mism[d - 1] < SETTLING * m and clean(d, mism[d - 1]):
                return d
    return 0
