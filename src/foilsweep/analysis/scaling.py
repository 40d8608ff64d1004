"""Log–log power-law fits with confidence intervals: −ū ∝ mu_t^a, P̄ ∝ mu_t^b (fig:mutscaling).

A fit y = C x^a is ordinary least squares of log y on log x; the interval of the exponent is the Student-t
interval of the slope (n - 2 degrees of freedom), which assumes independent, roughly log-normal scatter.
The fits never use the paper's exponents (1/4, 5/12, in :mod:`foilsweep.analysis.paper`): compare them
with the fitted interval, do not fit to them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import paper

__all__ = ["PowerLaw", "fit_power_law", "local_exponents", "PAPER_SCALING"]

#: The paper's exponents (fig:mutscaling), for comparison only: -ū ∝ mu_t^(1/4), P̄ ∝ mu_t^(5/12)
#: (from :mod:`foilsweep.analysis.paper`, where they are cited)
PAPER_SCALING = {"speed": paper.SPEED_EXPONENT.value, "power": paper.POWER_EXPONENT.value}


class PowerLaw(NamedTuple):
    """A fitted power law y = prefactor * x ** exponent.

    exponent : float
        Least-squares slope of log y against log x.
    interval : (float, float)
        Confidence interval of the exponent at level ``confidence`` (NaN bounds with only two points).
    prefactor : float
        C = exp(intercept).
    prefactor_interval : (float, float)
        Confidence interval of C at the same level.
    stderr : float
        Standard error of the exponent.
    r2 : float
        Coefficient of determination of the log–log fit.
    n : int
        Number of points used.
    """

    exponent: float
    interval: tuple[float, float]
    prefactor: float
    prefactor_interval: tuple[float, float]
    stderr: float
    r2: float
    n: int

    def covers(self, exponent: float) -> bool:
        """Whether ``exponent`` (e.g. the paper's 1/4 or 5/12) lies inside the confidence interval."""
        return bool(self.interval[0] <= exponent <= self.interval[1])

    def deviation(self, exponent: float) -> float:
        """(fitted - ``exponent``) in standard errors: how far the fit is from a reference value."""
        if not np.isfinite(self.stderr):
            return float("nan")
        return float((self.exponent - exponent) / self.stderr) if self.stderr > 0 else float("inf")


def fit_power_law(x, y, confidence: float = 0.95, x_range: tuple[float, float] | None = None) -> PowerLaw:
    """Fit y = C x^a by least squares in log–log coordinates, with a confidence interval on a.

    Parameters
    ----------
    x, y : array_like
        Positive data (pass -ū, not ū, for the speed). Non-finite pairs are dropped.
    confidence : float
        Level of the intervals, in (0, 1); default 0.95.
    x_range : (float, float), optional
        Fit only the points with x_range[0] <= x <= x_range[1] (shows how the exponent depends on the range).

    Returns
    -------
    PowerLaw
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"x and y must have the same length, got {x.size} and {y.size}")
    try:
        confidence = float(confidence)
    except (TypeError, ValueError):
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}") from None
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    keep = np.isfinite(x) & np.isfinite(y)
    if x_range is not None:
        lo, hi = x_range
        keep &= (x >= lo) & (x <= hi)
    x, y = x[keep], y[keep]
    if np.any(x <= 0):
        raise ValueError("x must be positive for a log–log fit")
    if np.any(y <= 0):
        raise ValueError("y must be positive for a log–log fit (pass -ū for a leftward speed)")
    if x.size < 2 or np.ptp(x) == 0:
        raise ValueError("x must hold at least two distinct finite values")
    u, v = np.log(x), np.log(y)
    n = u.size
    ubar, vbar = u.mean(), v.mean()
    suu = np.sum((u - ubar) ** 2)
    a = float(np.sum((u - ubar) * (v - vbar)) / suu)
    b = float(vbar - a * ubar)
    resid = v - (a * u + b)
    sst = float(np.sum((v - vbar) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / sst if sst > 0 else 1.0
    if n > 2:
        sigma2 = float(np.sum(resid**2)) / (n - 2)
        se_a = np.sqrt(sigma2 / suu)
        se_b = np.sqrt(sigma2 * (1.0 / n + ubar**2 / suu))
        from scipy import stats  # here, not at the top: it costs a second of every job's start-up

        q = float(stats.t.ppf(0.5 + confidence / 2, n - 2))
        interval = (a - q * se_a, a + q * se_a)
        pre_interval = (float(np.exp(b - q * se_b)), float(np.exp(b + q * se_b)))
    else:
        se_a = float("nan")
        interval = (float("nan"), float("nan"))
        pre_interval = (float("nan"), float("nan"))
    return PowerLaw(
        a, (float(interval[0]), float(interval[1])), float(np.exp(b)), pre_interval, float(se_a), r2, n
    )


def local_exponents(x, y) -> tuple[np.ndarray, np.ndarray]:
    """Local log–log slopes d log y / d log x between consecutive points (sorted by x).

    Returns (geometric-mean x of each pair, slope): a power law has a flat curve; a drifting one shows that
    the fitted exponent depends on the range.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"x and y must have the same length, got {x.size} and {y.size}")
    if np.any(x <= 0) or np.any(y <= 0):
        raise ValueError("x and y must be positive")
    order = np.argsort(x)
    u, v = np.log(x[order]), np.log(y[order])
    return np.exp(0.5 * (u[1:] + u[:-1])), np.diff(v) / np.diff(u)
