"""When a trajectory has settled: its stroboscopic map has converged onto a periodic orbit (in the body frame
for a free base, with -u_bar and P_bar no longer drifting). Drives ``simulate(settle=...)`` and the sweeps.

The criterion (sound, not a window test; docs/settle.md derives it):

1. **Class.** From the free-end state P_k = (y(1, k), y_t(1, k)) at the integer times k of the trailing
   ``window`` periods (scaled by half its range over the last period, as :mod:`foilsweep.analysis.periodicity`
   does), the period N is the smallest N <= ``max_period`` whose returns max_k |P_k - P_{k-N}| are below
   ``class_rtol`` and 10 times below every smaller N's. The class (N and whether the orbit is symmetric under
   y -> -y, t -> t + 1/2 + j, tested on the whole body state) must be the same on the first and on the second
   half of the window, and no divisor N' of N may still become the period: the last N'-return of the free
   end, less twice the remaining-change bound of item 3, must stay at ``class_rtol`` or above (a period-1
   orbit approached through a flip, multiplier near -1, otherwise passes for period 2).
2. **Contraction.** On the whole body state X_k (y and y_t on every node; for a free base also x - x(0) and
   x_t, i.e. the body frame), the N-return distances r_k = |X_k - X_{k-N}| (max norm, scaled) of a state
   converging onto a period-N orbit decay like |rho|^(k/N), rho the leading Floquet multiplier of the orbit
   (of its N-period map). A least-squares fit of log r_k over the last ``window + fit`` periods gives |rho|.
3. **Remaining change.** The distance of X_k from the orbit is bounded by the geometric series of the
   returns that follow, r_k / (1 - |rho|). The point is settled when this bound, taken at the *start* of the
   analysed window (so every period the reduction looks at is on the attractor), is below ``rtol`` — or when
   every return in the window is already below ``rtol * 1e-3`` (round-off level, no decay left to fit).
4. **Free base.** In addition the per-period means of the swimming speed and of the input power must drift by
   less than ``drift`` per period relative to their size: the least-squares slope over the window of their
   N-period means, plus twice its standard error.

A quasi-periodic or chaotic state has no N with decaying returns (or a fitted |rho| >= 1) and never settles:
it runs to the cap. A slowly contracting orbit (|rho| close to 1) settles only once its returns are small
enough for the bound, which is what makes the stop safe where a plain "returns below a tolerance" test is
not.
"""

from __future__ import annotations

import json
import math
import numbers
from collections import deque
from dataclasses import dataclass

import numpy as np

__all__ = ["SETTLE_DEFAULTS", "SettleMonitor", "SettleVerdict", "check_settle"]

#: Tolerances and windows of the criterion (the keys of ``simulate(settle=...)`` and of a sweep's ``settle``).
SETTLE_DEFAULTS = {
    "rtol": 5e-4,  # bound on the distance from the orbit over the analysed window, relative to the motion
    "drift": 1e-5,  # free base: drift per period of -u_bar and P_bar, relative to their size
    "fit": 10,  # periods before the window that the contraction fit also uses
    "min_periods": 0,  # never stop before this many periods (the window + fit is the minimum anyway)
    "window": 20,  # trailing periods that must be on the attractor (a sweep passes its own window)
    "max_period": 20,  # longest period tested (a sweep passes periodicity.max_period)
    "class_rtol": 1e-3,  # return tolerance of the class test (a sweep passes periodicity.rtol)
    "stop": True,  # False: only monitor (report settled / contraction at the end, run the full length)
}
_POSITIVE_FLOATS = ("rtol", "drift", "class_rtol")
_NONNEGATIVE_INTS = ("fit", "min_periods")
_POSITIVE_INTS = ("window", "max_period")
#: a genuine period N returns this many times better than every smaller N (as in analysis.periodicity)
SEPARATION = 10.0
#: returns below rtol * ROUND_OFF need no contraction fit: they are at the solver's noise level
ROUND_OFF = 1e-3
#: returns this far above the window's median are decay, not the nonlinear solves' noise (about 1e-5 of
#: the motion at the default tol)
NOISE_BAND = 10.0
#: returns below this fraction of the motion are in the linear regime around the orbit (geometric decay)
LINEAR = 1e-2
#: the window's returns are growing when the mean log return of its second half exceeds the first's by this
GROWTH = math.log(3.0)


def check_settle(settle) -> dict | None:
    """Validate ``settle`` (None, True or a mapping of :data:`SETTLE_DEFAULTS` keys); the full mapping.

    Raises ValueError naming the offending key.
    """
    if settle is None or settle is False:
        return None
    if settle is True:
        settle = {}
    if not isinstance(settle, dict):
        raise ValueError(
            f"settle must be None, True or a mapping of {sorted(SETTLE_DEFAULTS)}, got {settle!r}"
        )
    unknown = sorted(set(settle) - set(SETTLE_DEFAULTS))
    if unknown:
        raise ValueError(f"settle: unknown key(s) {unknown}; known: {sorted(SETTLE_DEFAULTS)}")
    out = dict(SETTLE_DEFAULTS, **settle)
    for key in _POSITIVE_FLOATS:
        value = out[key]
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (0 < float(value) < 1):
            raise ValueError(f"settle.{key} must be a number in (0, 1), got {value!r}")
        out[key] = float(value)
    for key in _NONNEGATIVE_INTS + _POSITIVE_INTS:
        value = out[key]
        minimum = 1 if key in _POSITIVE_INTS else 0
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
            raise ValueError(f"settle.{key} must be an integer >= {minimum}, got {value!r}")
        out[key] = int(value)
    if not isinstance(out["stop"], bool):
        raise ValueError(f"settle.stop must be true or false, got {out['stop']!r}")
    if out["window"] < 2:
        raise ValueError(f"settle.window must be >= 2 (one period cannot be compared), got {out['window']}")
    return out


@dataclass(frozen=True)
class SettleVerdict:
    """The criterion at one integer time: settled or not, and what it measured."""

    settled: bool
    period: int  # N of the candidate orbit, 0 if none
    symmetric: bool
    contraction: float  # |rho| of the leading Floquet multiplier of the N-period map, NaN if not fitted
    bound: float  # bound on the distance from the orbit at the window's start (relative), inf if none
    drift: float  # free base: the larger relative drift per period of -u_bar and P_bar (NaN: fixed)
    why: str  # what is missing when not settled ("" when settled)


_NOT_YET = SettleVerdict(False, 0, False, math.nan, math.inf, math.nan, "too few periods")


class SettleMonitor:
    """Feeds on one sample per integer time (and the half period before it) and judges the criterion.

    ``push(state, half, free_end, speed, power, scale)``: ``state``/``half`` the whole-body state vectors
    (unscaled) at t = k and t = k - 1/2, ``free_end`` the free end's (y, y_t) at t = k, ``speed``/``power``
    the period's mean -u_bar and P_bar, ``scale`` the motion's (y, y_t) scale over the period.
    ``verdict()`` judges at the last pushed time.
    """

    def __init__(self, settle: dict, free: bool, n: int, heave_speed: float):
        self.settle = settle
        self.free = free
        self.n = n
        self.heave_speed = heave_speed
        need = settle["window"] + settle["max_period"] + 2
        self._states: list = []  # the whole run: the contraction is measured where the decay was
        self._halves: deque = deque(maxlen=need)
        self._ends: deque = deque(maxlen=need)
        self._speed: deque = deque(maxlen=settle["window"])
        self._power: deque = deque(maxlen=settle["window"])
        self._scale = np.ones(2)
        self.periods = 0  # integer times pushed after the first
        self.first_settled: float = math.nan  # periods run when the criterion first held
        self.first_verdict: SettleVerdict | None = None  # the verdict then (its contraction was fitted)

    def push(self, state, half, free_end, speed, power, scale) -> None:
        if self._states:
            self.periods += 1
            self._speed.append(speed)
            self._power.append(power)
        self._states.append(np.asarray(state, dtype=float))
        self._halves.append(None if half is None else np.asarray(half, dtype=float))
        self._ends.append(np.asarray(free_end, dtype=float))
        scale = np.asarray(scale, dtype=float)
        floor = max(float(np.max(scale)), 1e-300)
        self._scale = np.where(scale > 1e-12 * floor, scale, floor)

    # --- the pieces of the criterion -------------------------------------------------------------------
    def _body_scale(self) -> np.ndarray:
        """Per-entry scale of the body state vector: y-like entries by the y scale, velocities by y_t's."""
        m = self.n + 1
        sy, syt = self._scale
        if self.free:  # x - x0, y, x_t, y_t
            return np.concatenate([np.full(m, sy), np.full(m, sy), np.full(m, syt), np.full(m, syt)])
        return np.concatenate([np.full(m, sy), np.full(m, syt)])

    def _period(self, window: int) -> tuple[int, float]:
        """The smallest clean N from the free-end returns over the last ``window`` periods; its mismatch."""
        ends = np.array(list(self._ends)[-(window + 1) :]) / self._scale
        mism = np.full(self.settle["max_period"], np.nan)
        for N in range(1, self.settle["max_period"] + 1):
            if ends.shape[0] >= 2 * N + 1:
                mism[N - 1] = float(np.max(np.abs(ends[N:] - ends[:-N])))
        for N in range(1, mism.size + 1):
            m = mism[N - 1]
            if not (m < self.settle["class_rtol"]):
                continue
            smaller = mism[: N - 1]
            smaller = smaller[np.isfinite(smaller)]
            if smaller.size == 0 or np.min(smaller) >= SEPARATION * m:
                return N, m
        return 0, math.nan

    def _symmetric(self, states: list, halves: list, N: int, tol: float) -> bool:
        """Whether the orbit maps to itself under y -> -y, t -> t + 1/2 + j on these samples (odd N only)."""
        if N % 2 == 0 or any(h is None for h in halves):
            return False
        m = self.n + 1
        sign = np.ones(len(states[0]))
        if self.free:
            sign[m : 2 * m] = -1.0  # y
            sign[3 * m :] = -1.0  # y_t
        else:
            sign[:] = -1.0
        scale = self._body_scale()
        X = np.array(states) / scale
        H = np.array(halves) / scale  # H[i] is the state at t_i - 1/2
        for j in range(N):
            # X(t_i + 1/2 + j) = H[i + j + 1]
            count = X.shape[0] - j - 1
            if count < N:
                continue
            worst = float(np.max(np.abs(H[j + 1 : j + 1 + count] - sign * X[:count])))
            if worst < tol:
                return True
        return False

    def returns(self, N: int) -> np.ndarray:
        """Whole-body N-returns r_i = |X_i - X_{i-N}| (max norm, scaled by the current motion scale) at every
        integer time i >= N of the run, oldest first."""
        X = np.array(self._states) / self._body_scale()
        return np.max(np.abs(X[N:] - X[:-N]), axis=1)

    def verdict(self) -> SettleVerdict:
        s = self.settle
        window = s["window"]
        if self.periods < max(s["min_periods"], window + s["fit"]):
            return _NOT_YET
        N, mism = self._period(window)
        if N == 0:
            return SettleVerdict(False, 0, False, math.nan, math.inf, math.nan, "no period returns")
        r = self.returns(N)
        in_window = r[-(window - N + 1) :] if window > N else r[-1:]
        worst = float(np.max(in_window))
        floor = float(np.median(in_window))
        contraction = _contraction(r, floor, N, s["fit"])
        if worst < s["rtol"] * ROUND_OFF:
            bound = worst
        elif math.isfinite(contraction) and contraction < 1.0:
            bound = worst / (1.0 - contraction)
        else:
            bound = math.inf
        half = in_window.size // 2
        growing = half >= 2 and (
            np.mean(np.log(np.maximum(in_window[half:], 1e-300)))
            > np.mean(np.log(np.maximum(in_window[:half], 1e-300))) + GROWTH
        )
        states = list(self._states)[-(window + 1) :]
        halves = list(self._halves)[-(window + 1) :]
        mid = (window + 1) // 2
        tol = max(s["class_rtol"], 2 * mism)
        sym_first = self._symmetric(states[: mid + 1], halves[: mid + 1], N, tol)
        sym_second = self._symmetric(states[mid:], halves[mid:], N, tol)
        first_N = self._period_of(states[: mid + 1], N)
        drift = self._drift(N) if self.free else math.nan
        why = ""
        if bound >= s["rtol"]:
            why = "returns not yet below the bound" if math.isfinite(bound) else "returns not contracting"
        elif growing:
            why = "returns growing over the window"
        elif sym_first != sym_second or first_N != N:
            why = "class differs between the halves of the window"
        elif not self._shorter_period_ruled_out(N, bound):
            why = "a shorter period is not ruled out"
        elif self.free and not drift < s["drift"]:
            why = "speed or power still drifting"
        verdict = SettleVerdict(not why, N, sym_second, contraction, bound, drift, why)
        if verdict.settled and self.first_verdict is None:
            self.first_settled = float(self.periods)
            self.first_verdict = verdict
        return verdict

    def _drift(self, N: int) -> float:
        """The larger drift per period of -u_bar and P_bar over the window, relative to their size, as the
        least-squares slope of their N-period means (a period-N orbit's per-period means repeat every N
        periods) plus twice the slope's standard error. The error counts: where the per-period means
        scatter (a slow swimmer at mu_t <= 1 whose -u_bar wanders by 4e-4 of itself from period to period),
        a slope fitted through the scatter can come out below ``drift`` by chance while -u_bar still creeps
        at twice that (docs/settle.md)."""
        drift = 0.0
        for series, floor in ((self._speed, 1e-3 * self.heave_speed), (self._power, 1e-300)):
            values = np.array(series)
            size = max(abs(float(np.mean(values))), floor)
            blocks = values.size // N
            means = values[values.size - blocks * N :].reshape(blocks, N).mean(axis=1)
            slope, error = _fit_slope_error(N * np.arange(blocks), means)
            drift = max(drift, (abs(slope) + 2.0 * error) / size)
        return drift

    def _shorter_period_ruled_out(self, N: int, bound: float) -> bool:
        """Whether the orbit the state converges to is certainly not periodic with a divisor N' of N.

        Its minimal period divides N. The state is within ``bound`` of it, so each free-end sample moves by
        at most ``bound`` (the body norm's scale is the free end's) and the orbit's N'-return is at least
        the last one minus 2 ``bound``; that must stay at ``class_rtol`` or above. Otherwise a period-N'
        orbit approached through a decaying N-periodic transient passes for period N (a period-1 orbit
        near a period doubling, multiplier close to -1: its 1-returns are still above class_rtol when
        its 2-returns are far below, and the 2-period map contracts)."""
        ends = np.array(list(self._ends)[-(N + 1) :]) / self._scale
        for shorter in range(1, N):
            if N % shorter == 0:
                last = float(np.max(np.abs(ends[-1] - ends[-1 - shorter])))
                if last - 2.0 * bound < self.settle["class_rtol"]:
                    return False
        return True

    def _period_of(self, states: list, N: int) -> int:
        """N again on the first half of the window (its free-end returns within class_rtol), else 0."""
        count = len(states)
        ends = np.array(list(self._ends)[-(self.settle["window"] + 1) :][:count]) / self._scale
        if ends.shape[0] < N + 1:
            return N  # too short to tell: no evidence against
        m = float(np.max(np.abs(ends[N:] - ends[:-N])))
        return N if m < self.settle["class_rtol"] else 0


def _contraction(r: np.ndarray, floor: float, N: int, fit: int) -> float:
    """|rho| of the N-period map from the decay of the returns ``r`` (every integer time, oldest first).

    Only returns in the linear regime (below LINEAR of the motion) and clearly above the noise floor (10
    times the window's median return) measure the decay: the last ``fit`` of them are fitted by least
    squares in log r. With fewer than three, the decay was faster than the periods sample it: the drop from
    the last return above LINEAR to the first return below the noise band after it bounds |rho| from above.
    NaN when the run never showed a decay (it started on its attractor): no contraction can be claimed.
    """
    lo = NOISE_BAND * floor
    decay = np.nonzero((r < LINEAR) & (r > lo))[0]
    if decay.size >= 3:
        idx = decay[-fit:] if fit >= 3 else decay[-3:]
        return math.exp(_fit_slope(idx, np.log(r[idx])) * N)
    above = np.nonzero(r >= LINEAR)[0]
    if above.size == 0:
        return math.nan
    start = above[-1]
    below = np.nonzero(r[start + 1 :] <= lo)[0]
    if below.size == 0:
        return math.nan
    gap = int(below[0]) + 1
    return min(1.0, (max(float(r[start + gap]), 1e-300) / float(r[start])) ** (N / gap))


def _fit_slope(x: np.ndarray, y: np.ndarray) -> float:
    x = x.astype(float) - x.mean()
    return float(np.dot(x, y - y.mean()) / np.dot(x, x))


def _fit_slope_error(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares slope of y(x) and its standard error (0 with fewer than 4 points: too few to say)."""
    if x.size < 2:
        return 0.0, 0.0
    slope = _fit_slope(x, y)
    if x.size < 4:
        return slope, 0.0
    xc = x.astype(float) - x.mean()
    residual = y - y.mean() - slope * xc
    return slope, math.sqrt(float(np.dot(residual, residual)) / (x.size - 2) / float(np.dot(xc, xc)))


def settle_attrs(settle: dict | None, verdict: SettleVerdict | None, periods_run: float, monitor) -> dict:
    """The attributes ``simulate`` records about settling (``settle`` "" when it was not asked for)."""
    if settle is None:
        return {"settle": "", "periods_run": float(periods_run)}
    v = verdict or _NOT_YET
    first = monitor.first_verdict if monitor is not None else None
    # a monitored run that settled long before its end has only round-off returns left: the contraction
    # fitted when it first settled is the one that measured the decay
    contraction = v.contraction
    if first is not None and not math.isfinite(contraction):
        contraction = first.contraction
    return {
        "settle": json.dumps(settle, sort_keys=True),
        "periods_run": float(periods_run),
        "settled": int(v.settled),
        "settle_period": int(v.period),
        "settle_symmetric": int(v.symmetric),
        "contraction": float(contraction),
        "settle_bound": float(v.bound),
        "settle_drift": float(v.drift),
        "settle_reason": v.why,
        "settled_after": float(monitor.first_settled) if monitor is not None else math.nan,
    }
