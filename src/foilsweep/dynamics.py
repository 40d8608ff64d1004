"""The largest Lyapunov exponent of the stroboscopic (period-1) map of one trajectory, by Benettin's method
with a twin trajectory renormalised every heave period through exact restarts (issue 13, item 1).

Method. The reference is run for ``transient`` periods (or continued from ``restart=``). The twin starts
from the reference's solver state with every history level of the curvature unknowns shifted by the same
small smooth shape (sin(pi s / 2) + 0.3 cos(3 pi s / 2)), scaled to distance ``d0``: a kick, since
the positions' history is left alone. The first ``align`` (3) periods let the separation turn onto the
leading direction and are not counted. Then, every period, reference and twin
are each advanced one period by ``simulate(restart=..., periods=1)``; their separation ``d_k`` is measured
in the state norm below; the per-period log growth is ``g_k = ln(d_k / d0)``; the twin's full solver state
is put back to distance ``d0`` along the current separation: every history level of positions, velocities
and unknowns becomes ``ref + (d0 / d_k) (twin - ref)`` (one factor for all, so the BDF history stays a
consistent, to first order, difference of two solver states), with the reference's quasi-Newton inverse
Jacobian, levels and accumulators. lambda_1 = mean g_k per heave period.

State norm (curvature units, fixed weights, so the same for every trajectory):

    |dX|^2 = mean_j dz_j^2 + mean_j (dz_t,j / 2 pi)^2,     j = 0 .. n-1,

z the curvature unknowns at t = k (kappa on nodes 0..n-1, kappa(1) = 0 built in; for a pinned edge z_0 is
the angle theta(0)), z_t their BDF2 rate (3 z_k - 4 z_{k-1} + z_{k-2}) / (2 dt) from the solver's own
history. The free base's X0 is not in it (the body frame: a swimmer's drift is not a separation). Positions
and velocities follow from z by the inextensible reconstruction, so the norm sees the whole shape.

Solver tolerance. The nonlinear solves' error is a non-smooth function of the state (the iteration count
jumps), so it adds noise to the separation; at the default ``tol`` (1e-3) it is about 1e-5 of the motion
per period (docs/settle.md), which drowns d0 = 1e-6 (a damped periodic point then shows lambda_1 = +1.9).
Reference and twin therefore run at ``tol`` = 1e-9 by default (about 1.6x the iterations a step).

Uncertainty. ``lyapunov_error`` is the standard error of the mean of the per-period growth over
``blocks`` consecutive blocks (the per-period values are correlated over a few periods; block means are
nearly independent).

Friction. The Coulomb law is regularised (u / sqrt(|u|^2 + eps^2), eps = friction_eps 2 pi A), so the map
is smooth and the twin measures its derivative as long as the separation (d0 in curvature units, velocity
differences about 2 pi d0) stays far below eps's scale — 1e-6 against 2 pi A 1e-3 by default. At a
sticking point the regularised map's derivative is large (1 / eps); the estimate is then the exponent of
the regularised system, which tends to that of the non-smooth one only as eps -> 0 with d0 << eps.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .restart import RestartState
from .simulate import simulate

__all__ = ["LyapunovResult", "lyapunov", "separation", "renormalise"]


@dataclass(frozen=True)
class LyapunovResult:
    """lambda_1 per heave period, its standard error, and the per-period log growth ``growth`` (ln(d_k/d0))
    of the counted periods (``aligning``: the first ``align`` periods, not counted).

    ``reference`` and ``twin`` are the last period's trajectories (either continues with
    ``simulate(restart=)``); ``seconds`` the wall time; ``blocks`` the blocks the error is from."""

    lyapunov: float
    lyapunov_error: float
    growth: np.ndarray
    aligning: np.ndarray
    d0: float
    blocks: int
    reference: xr.Dataset
    twin: xr.Dataset
    seconds: float

    def running_mean(self) -> np.ndarray:
        """The estimate after each period (its convergence)."""
        return np.cumsum(self.growth) / np.arange(1, self.growth.size + 1)


def _curvature_state(state: xr.Dataset) -> np.ndarray:
    """(z, z_t / 2 pi) at the state's time, z the unknowns 0..n-1 (not the free base's X0)."""
    n = int(state.attrs["n"])
    dt = 1.0 / int(state.attrs["steps_per_period"])
    z = np.asarray(state["restart_unknowns"].values, dtype=float)[:, :n]
    rate = (3.0 * z[0] - 4.0 * z[1] + z[2]) / (2.0 * dt)
    return np.concatenate([z[0], rate / (2.0 * math.pi)])


def separation(reference: xr.Dataset | RestartState, twin: xr.Dataset | RestartState) -> float:
    """Distance of two solver states in the module's state norm (curvature units)."""
    a, b = (x.dataset if isinstance(x, RestartState) else x for x in (reference, twin))
    diff = _curvature_state(b) - _curvature_state(a)
    n = int(a.attrs["n"])
    return math.sqrt(float(np.sum(diff**2)) / n)


_SCALED = ("restart_position", "restart_velocity", "restart_unknowns")


def renormalise(reference: xr.Dataset, twin: xr.Dataset, d0: float) -> xr.Dataset:
    """The twin's full solver state moved to distance ``d0`` from the reference along their separation: every
    history level of positions, velocities and unknowns scaled by one factor; inverse Jacobian, levels and
    accumulators the reference's. A restart state (``simulate(restart=)`` takes it)."""
    d = separation(reference, twin)
    if not (d > 0.0 and math.isfinite(d)):
        raise ValueError(f"twin and reference are {d!r} apart: nothing to renormalise")
    factor = d0 / d
    ref = RestartState.of(reference).dataset
    out = ref.copy(deep=True)
    for name in _SCALED:
        r = np.asarray(ref[name].values, dtype=float)
        w = np.asarray(twin[name].values, dtype=float)
        out[name] = (ref[name].dims, r + factor * (w - r), ref[name].attrs)
    return out


def _perturbed(reference: xr.Dataset, d0: float) -> xr.Dataset:
    """The reference's state with every level of the curvature unknowns shifted by one smooth shape, scaled
    to distance ``d0`` (a kick: the positions' history stays, so the first step sees a rate change too)."""
    n = int(reference.attrs["n"])
    s = np.arange(n) / n
    shape = np.sin(0.5 * math.pi * s) + 0.3 * np.cos(1.5 * math.pi * s)
    if reference.attrs.get("leading_edge") == "pinned":
        shape[0] = 0.0
    out = RestartState.of(reference).dataset.copy(deep=True)
    z = np.array(out["restart_unknowns"].values, dtype=float)
    trial = out.copy(deep=True)
    zt = z.copy()
    zt[:, :n] += shape
    trial["restart_unknowns"] = (out["restart_unknowns"].dims, zt)
    unit = separation(out, trial)
    z[:, :n] += shape * (d0 / unit if unit > 0 else d0)
    out["restart_unknowns"] = (out["restart_unknowns"].dims, z)
    return out


def lyapunov(
    A: float | None = None,
    B: float | None = None,
    mu_t: float | None = None,
    mu_f: float | None = None,
    *,
    periods: int = 50,
    transient: int = 20,
    d0: float = 1e-6,
    blocks: int = 5,
    align: int = 3,
    tol: float = 1e-9,
    restart: xr.Dataset | RestartState | None = None,
    **simulate_kwargs,
) -> LyapunovResult:
    """Largest Lyapunov exponent of the period-1 map (per heave period) with its standard error.

    Runs the reference ``transient`` periods (from rest, or on from ``restart=``, e.g. a settled trajectory;
    ``transient=0`` starts measuring right there), then ``periods`` Benettin periods of reference and twin
    (see the module's docstring for the method, the state norm and how friction affects it).
    ``simulate_kwargs`` go to every ``simulate`` call (n, steps_per_period, base, friction_eps, tol, ...).
    Cost: reference and twin over ``align + periods`` plus the transient once, one ``simulate`` call per
    period each (about 10 ms overhead a call): measured 1.7x a plain run of the same length at the same
    ``tol`` with a transient as long as the measurement, 2.6x with a short one; the tight ``tol`` itself
    costs about 2x the default's (docs/analysis.md).

    ValueError (naming the argument) for d0 <= 0, periods < 2, transient < 0 or blocks outside 2..periods.
    """
    if isinstance(d0, bool) or not isinstance(d0, (int, float)) or not (math.isfinite(d0) and d0 > 0):
        raise ValueError(f"d0 must be a positive finite number, got {d0!r}")
    if isinstance(periods, bool) or not isinstance(periods, (int, np.integer)) or periods < 2:
        raise ValueError(f"periods must be an integer >= 2 (one growth is no mean), got {periods!r}")
    if isinstance(transient, bool) or not isinstance(transient, (int, np.integer)) or transient < 0:
        raise ValueError(f"transient must be an integer >= 0, got {transient!r}")
    if isinstance(align, bool) or not isinstance(align, (int, np.integer)) or align < 0:
        raise ValueError(f"align must be an integer >= 0, got {align!r}")
    if isinstance(blocks, bool) or not isinstance(blocks, (int, np.integer)) or not 2 <= blocks <= periods:
        raise ValueError(f"blocks must be an integer in [2, periods], got {blocks!r}")
    for key in ("periods", "restart", "kappa0", "kappa_t0", "settle"):
        if key in simulate_kwargs:
            raise ValueError(f"{key} is not a simulate keyword lyapunov passes on")
    spp = simulate_kwargs.get("steps_per_period")
    kw = dict(simulate_kwargs, tol=tol)
    kw.setdefault("save_every", spp if spp is not None else None)
    started = time.perf_counter()
    params = dict(A=A, B=B, mu_t=mu_t, mu_f=mu_f)
    if restart is None:
        ref = simulate(**params, periods=max(transient, 1), **kw)
        if kw["save_every"] is None:
            kw["save_every"] = int(ref.attrs["steps_per_period"])
    else:
        if kw["save_every"] is None:
            state = restart.dataset if isinstance(restart, RestartState) else restart
            kw["save_every"] = int(state.attrs["steps_per_period"])
        ref = restart if transient == 0 else simulate(**params, restart=restart, periods=transient, **kw)
        if isinstance(ref, RestartState):
            ref = ref.dataset
    twin_state = _perturbed(ref, d0)
    growth = np.empty(align + periods)
    for k in range(align + periods):
        ref = simulate(restart=ref, periods=1, **kw)
        twin = simulate(restart=twin_state, periods=1, **kw)
        d = separation(ref, twin)
        growth[k] = math.log(d / d0) if d > 0 else -math.inf
        if k + 1 < align + periods:
            twin_state = renormalise(ref, twin, d0)
    counted = growth[align:]
    mean = float(np.mean(counted))
    size = periods // blocks
    block_means = counted[: size * blocks].reshape(blocks, size).mean(axis=1)
    error = float(np.std(block_means, ddof=1) / math.sqrt(blocks))
    seconds = time.perf_counter() - started
    return LyapunovResult(mean, error, counted, growth[:align], float(d0), blocks, ref, twin, seconds)
