"""Dynamics of the stroboscopic (period-1) map of one trajectory (issue 13): the largest Lyapunov exponent
by Benettin's method with a twin trajectory renormalised every heave period through exact restarts
(:func:`lyapunov`, item 1; its loop :func:`benettin` is pure and also runs plain maps, :func:`map_lyapunov`,
checked on the Henon map); the leading Floquet multipliers of a periodic orbit by Arnoldi on twin runs of
its N-period map (:func:`floquet`, item 2); the rotation number of the stroboscopic section by a weighted
Birkhoff average (:func:`rotation_number`, item 4); the state class (:func:`classify`, item 3) and all of it
for one trajectory (:func:`characterise`, what a sweep stores). docs/analysis.md has the measurements.

The rest of this docstring is the Lyapunov exponent's method.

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

from .restart import RestartState, SolverState
from .simulate import _advance, _plan, _state_dataset, simulate

__all__ = [
    "DYNAMICS_CLASSES",
    "FLOQUET_KINDS",
    "DynamicsSummary",
    "FloquetResult",
    "KrylovEigen",
    "LyapunovResult",
    "RotationResult",
    "arnoldi",
    "benettin",
    "block_estimate",
    "characterise",
    "classify",
    "floquet",
    "lyapunov",
    "map_lyapunov",
    "renormalise",
    "rotation_number",
    "section",
    "separation",
    "weighted_birkhoff",
    "zero_allowance",
]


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
    #: the reference's free end (y(1), y_t(1)) after each period (aligning ones first): shape (periods, 2)
    section: np.ndarray | None = None

    def aligning_section(self) -> np.ndarray:
        """:attr:`section` (every period the reference ran, aligning ones included); empty if none."""
        return np.empty((0, 2)) if self.section is None else np.asarray(self.section, dtype=float)

    def running_mean(self) -> np.ndarray:
        """The estimate after each period (its convergence)."""
        return np.cumsum(self.growth) / np.arange(1, self.growth.size + 1)


def _field(state: xr.Dataset | SolverState, name: str) -> np.ndarray:
    """A restart_* field of a restart Dataset or of the kernel's state (``simulate._advance``)."""
    if isinstance(state, SolverState):
        return getattr(state, name.removeprefix("restart_"))
    return state[name].values


def _curvature_state(state: xr.Dataset | SolverState) -> np.ndarray:
    """(z, z_t / 2 pi) at the state's time, z the unknowns 0..n-1 (not the free base's X0)."""
    n = int(state.attrs["n"])
    dt = 1.0 / int(state.attrs["steps_per_period"])
    z = np.asarray(_field(state, "restart_unknowns"), dtype=float)[:, :n]
    rate = (3.0 * z[0] - 4.0 * z[1] + z[2]) / (2.0 * dt)
    return np.concatenate([z[0], rate / (2.0 * math.pi)])


def separation(reference: xr.Dataset | RestartState, twin: xr.Dataset | RestartState) -> float:
    """Distance of two solver states in the module's state norm (curvature units). (Also takes the checked
    ``restart.SolverState`` of either.)"""
    a, b = (x.dataset if isinstance(x, RestartState) else x for x in (reference, twin))
    diff = _curvature_state(b) - _curvature_state(a)
    n = int(a.attrs["n"])
    return math.sqrt(float(np.sum(diff**2)) / n)


_SCALED = ("restart_position", "restart_velocity", "restart_unknowns")


def renormalise(reference: xr.Dataset, twin: xr.Dataset, d0: float) -> xr.Dataset:
    """The twin's full solver state moved to distance ``d0`` from the reference along their separation: every
    history level of positions, velocities and unknowns scaled by one factor; inverse Jacobian, levels and
    accumulators the reference's. A restart state (``simulate(restart=)`` takes it)."""
    moved = _moved_twin(reference, twin, d0)
    ref = RestartState.of(reference).dataset
    out = ref.copy(deep=True)
    for name in _SCALED:
        out[name] = (ref[name].dims, moved[name], ref[name].attrs)
    return out


def _moved_twin(reference, twin, d0: float) -> dict[str, np.ndarray]:
    """The twin's positions, velocities and unknowns (every level) moved to distance ``d0`` from the
    reference's along their separation, by name (Datasets or the kernel's states)."""
    d = separation(reference, twin)
    if not (d > 0.0 and math.isfinite(d)):
        raise ValueError(f"twin and reference are {d!r} apart: nothing to renormalise")
    factor = d0 / d
    moved = {}
    for name in _SCALED:
        r = np.asarray(_field(reference, name), dtype=float)
        w = np.asarray(_field(twin, name), dtype=float)
        moved[name] = r + factor * (w - r)
    return moved


def _renormalised(reference: SolverState, twin: SolverState, d0: float) -> SolverState:
    """:func:`renormalise` for the kernel's states (``simulate._advance``): the same arithmetic, so the same
    bits, and the reference's attributes, inverse Jacobian, levels and accumulators (copies)."""
    moved = {name.removeprefix("restart_"): a for name, a in _moved_twin(reference, twin, d0).items()}
    return reference._replace(
        **moved,
        inverse_jacobian=reference.inverse_jacobian.copy(),
        levels=reference.levels.copy(),
        accumulators=reference.accumulators.copy(),
    )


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


# --- the Benettin core, shared by the foil and any plain map ---------------------------------------------


def benettin(step_reference, step_twin, reference, twin, distance, renormalise_to, d0: float, count: int):
    """Benettin's renormalised-twin iteration: ``count`` steps of reference and twin, the log growth of
    their distance after each, the twin put back to distance ``d0`` along the separation after each but
    the last.

    ``step_reference(state)`` / ``step_twin(state)`` advance one step of the map (the same map; two
    callables so the reference's can record what it passes), ``distance(a, b)`` is the norm of the
    separation and ``renormalise_to(reference, twin, d0)`` the twin moved to distance ``d0`` from the
    reference along it. Returns ``(growth, reference, twin)``: ``growth[k] = ln(d_k / d0)`` (-inf for a
    zero distance) and the last states. Pure: nothing but the callables touches the states, so a plain map
    (:func:`map_lyapunov`) and the foil (:func:`lyapunov`) run this same loop.
    """
    growth = np.empty(count)
    for k in range(count):
        reference = step_reference(reference)
        moved = step_twin(twin)
        d = distance(reference, moved)
        growth[k] = math.log(d / d0) if d > 0 else -math.inf
        twin = moved
        if k + 1 < count:
            twin = renormalise_to(reference, moved, d0)
    return growth, reference, twin


def block_estimate(growth: np.ndarray, blocks: int) -> tuple[float, float]:
    """The mean of the per-step log growth and its standard error over ``blocks`` consecutive block means
    (the per-step values are correlated over a few steps; block means are nearly independent)."""
    growth = np.asarray(growth, dtype=float)
    mean = float(np.mean(growth))
    size = growth.size // blocks
    block_means = growth[: size * blocks].reshape(blocks, size).mean(axis=1)
    return mean, float(np.std(block_means, ddof=1) / math.sqrt(blocks))


def map_lyapunov(
    step,
    x0,
    *,
    periods: int = 10000,
    transient: int = 100,
    d0: float = 1e-8,
    blocks: int = 10,
    align: int = 10,
    direction=None,
) -> LyapunovResult:
    """Largest Lyapunov exponent (per iterate) of a plain map ``x -> step(x)`` on numpy vectors, by the
    same renormalised twin as :func:`lyapunov` (:func:`benettin`), Euclidean distance. The twin starts at
    ``x + d0 direction`` (default: along the first axis) after ``transient`` iterates; ``align`` iterates
    are not counted. ``reference``/``twin`` of the result are the last states; ``section`` the reference's
    counted iterates. The known-answer check of the estimator: the Henon map (tests/test_dynamics.py)."""
    _check_benettin(d0, periods, transient, align, blocks)
    started = time.perf_counter()
    x = np.array(x0, dtype=float)
    for _ in range(transient):
        x = np.asarray(step(x), dtype=float)
    e = np.zeros_like(x)
    if direction is None:
        e.flat[0] = 1.0
    else:
        e = np.array(direction, dtype=float)
        if not (e.shape == x.shape and np.linalg.norm(e) > 0):
            raise ValueError(f"direction must be a nonzero vector of the state's shape {x.shape}")
    twin = x + d0 * e / np.linalg.norm(e)
    trail = []

    def step_reference(state):
        out = np.asarray(step(state), dtype=float)
        trail.append(out)
        return out

    def distance(a, b):
        return float(np.linalg.norm(b - a))

    def rescale(a, b, size):
        return a + (size / distance(a, b)) * (b - a)

    growth, ref, tw = benettin(
        step_reference, lambda s: np.asarray(step(s), dtype=float), x, twin, distance, rescale, d0,
        align + periods,
    )  # fmt: skip
    mean, error = block_estimate(growth[align:], blocks)
    return LyapunovResult(mean, error, growth[align:], growth[:align], float(d0), blocks, ref, tw,
                          time.perf_counter() - started, np.array(trail[align:]))  # fmt: skip


def _check_benettin(d0, periods, transient, align, blocks) -> None:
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


def _free_end_now(trajectory: xr.Dataset | SolverState) -> np.ndarray:
    """The free end's (y, y_t) at the trajectory's last saved time (a state's: its newest history level,
    the same numbers as the last step's saved row)."""
    if isinstance(trajectory, SolverState):
        return np.array([float(trajectory.position[0, 1, -1]), float(trajectory.velocity[0, 1, -1])])
    return np.array([float(trajectory["y"].values[-1, -1]), float(trajectory["y_t"].values[-1, -1])])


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
    Cost: reference and twin over ``align + periods`` plus the transient once, the kernel stepping one
    period a call for each on its own states (no Dataset a period; the last period through ``simulate``,
    so that ``reference`` and ``twin`` are trajectories): the steps themselves plus 5-16 % (band point,
    20 counted periods; benchmarks/lyapunov_loop.py), where one ``simulate`` call a period had cost 9-55 %
    more; the tight ``tol`` itself costs about 2x the default's (docs/analysis.md).

    ValueError (naming the argument) for d0 <= 0, periods < 2, transient < 0 or blocks outside 2..periods.
    """
    _check_benettin(d0, periods, transient, align, blocks)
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
    section = []  # the reference's free end (y, y_t) after every period: its stroboscopic section
    # Every period but the last runs on the kernel's own states (simulate._advance: the same steps, bit for
    # bit, without a Dataset a call); the last through simulate, so that reference and twin are trajectories
    values, nsteps = _plan(ref, periods=1, **kw)
    count = align + periods
    calls = {"reference": 0, "twin": 0}

    def advance(state, who):
        calls[who] += 1
        if calls[who] == count:
            state = _state_dataset(state) if isinstance(state, SolverState) else state
            return simulate(restart=state, periods=1, **kw)
        if not isinstance(state, SolverState):
            state = RestartState.of(state).solver_state()
        return _advance(values, nsteps, state, kw.get("progress"))

    def step_twin(state):
        return advance(state, "twin")

    def step_reference(state):
        out = advance(state, "reference")
        section.append(_free_end_now(out))
        return out

    growth, ref, twin = benettin(
        step_reference, step_twin, ref, _perturbed(ref, d0), separation, _renormalised, d0, count
    )
    mean, error = block_estimate(growth[align:], blocks)
    seconds = time.perf_counter() - started
    return LyapunovResult(mean, error, growth[align:], growth[:align], float(d0), blocks, ref, twin, seconds,
                          np.array(section))  # fmt: skip


# --- Floquet multipliers of periodic states (issue 13, item 2) -------------------------------------------

#: kinds of the leading multiplier (the cube's floquet_kind flag values; 0: not periodic / not measured)
FLOQUET_KINDS = ("undefined", "real_positive", "real_negative", "complex")


@dataclass(frozen=True)
class KrylovEigen:
    """Ritz values of a linear map from an Arnoldi (Krylov) factorisation, largest modulus first, with their
    residual estimates |h_{k+1,k} y_k| (the norm of A x - theta x for the Ritz vector x, unit norm)."""

    values: np.ndarray
    residuals: np.ndarray
    hessenberg: np.ndarray


def arnoldi(apply, v0: np.ndarray, k: int, rtol: float | None = None) -> KrylovEigen:
    """The (at most ``k``) Ritz values of the linear map ``apply`` (vector -> vector) on the Krylov space of
    ``v0``: Arnoldi with modified Gram-Schmidt, twice (re-orthogonalised). Pure: tested on matrices with
    known eigenvalues; :func:`floquet` applies it to the finite-difference action of the N-period map.
    Stops early at an invariant subspace (the new vector below 1e-14 of the map's scale) or, with ``rtol``,
    once the leading Ritz value's residual estimate is below ``rtol`` times its modulus."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"krylov must be an integer >= 1, got {k!r}")
    v0 = np.asarray(v0, dtype=float).ravel()
    if not np.linalg.norm(v0) > 0:
        raise ValueError("the start vector of the Krylov space is zero")
    V = [v0 / np.linalg.norm(v0)]
    H = np.zeros((k + 1, k))
    size = 0
    scale = 0.0
    for j in range(k):
        w = np.asarray(apply(V[j]), dtype=float).ravel()
        scale = max(scale, float(np.linalg.norm(w)))
        for _ in range(2):
            for i in range(j + 1):
                h = float(np.dot(V[i], w))
                H[i, j] += h
                w = w - h * V[i]
        H[j + 1, j] = float(np.linalg.norm(w))
        size = j + 1
        if H[j + 1, j] <= 1e-14 * max(scale, 1e-300):
            break
        if rtol is not None:
            ritz = _ritz(H, size)
            if ritz.residuals[0] < rtol * abs(ritz.values[0]):
                return ritz
        V.append(w / H[j + 1, j])
    return _ritz(H, size)


def _ritz(H: np.ndarray, size: int) -> KrylovEigen:
    values, vectors = np.linalg.eig(H[:size, :size])
    residuals = np.abs(H[size, size - 1] * vectors[size - 1, :])
    order = np.lexsort((-values.imag, -np.abs(values)))
    return KrylovEigen(values[order], residuals[order], H[: size + 1, :size].copy())


def _leading_kind(value: complex, residual: float) -> tuple[str, float]:
    """(kind, angle) of a leading Ritz value: complex when its imaginary part is above its residual estimate
    (a real pair perturbed into a complex one by noise is not told apart); else real of the real part's
    sign. The angle is |arg rho| in [0, pi]."""
    if abs(value.imag) > max(residual, 1e-12 * abs(value)):
        return "complex", abs(math.atan2(value.imag, value.real))
    return ("real_positive", 0.0) if value.real >= 0 else ("real_negative", math.pi)


@dataclass(frozen=True)
class FloquetResult:
    """Leading Floquet multipliers of a period-``period`` orbit: the Ritz values of its N-period map's
    Jacobian (``multipliers``, largest modulus first, with ``residuals``), the leading one's ``modulus``,
    ``kind`` (real_positive, real_negative or complex) and ``angle`` (|arg rho|), ``exponent`` =
    ln|rho| / N (per heave period: what :func:`lyapunov` estimates for a periodic orbit). ``reference`` is
    the orbit's state after N more periods, ``seconds`` the wall time."""

    multipliers: np.ndarray
    residuals: np.ndarray
    modulus: float
    kind: str
    angle: float
    period: int
    exponent: float
    d0: float
    reference: xr.Dataset
    seconds: float


_WEIGHTS = {"restart_position": 1.0, "restart_velocity": 1.0 / (2.0 * math.pi), "restart_unknowns": 1.0}


def _state_vector(state: xr.Dataset | SolverState) -> np.ndarray:
    """The solver state as one vector (every history level of positions, velocities and unknowns; velocities
    divided by 2 pi), in the body frame for a free base (x and X0 less the leading edge's x now), so that a
    swimmer's drift is not a change of state."""
    parts = []
    free = state.attrs.get("base") == "free"
    x_le = float(_field(state, "restart_position")[0, 0, 0]) if free else 0.0
    for name, weight in _WEIGHTS.items():
        a = np.array(_field(state, name), dtype=float)
        if free and name == "restart_position":
            a[:, 0, :] -= x_le
        if free and name == "restart_unknowns":
            a[:, -1] -= x_le
        parts.append(weight * a.ravel())
    return np.concatenate(parts)


def _displaced(state: xr.Dataset, delta: np.ndarray) -> xr.Dataset:
    """``state`` with the (weighted) vector ``delta`` added to its positions, velocities and unknowns; the
    inverse Jacobian, levels and accumulators are the state's (as :func:`renormalise` does)."""
    out = RestartState.of(state).dataset.copy(deep=True)
    for name, moved in _displacement(out, delta).items():
        out[name] = (out[name].dims, moved, out[name].attrs)
    return out


def _displaced_state(state: SolverState, delta: np.ndarray) -> SolverState:
    """:func:`_displaced` for the kernel's state: the same arithmetic (so the same bits), the rest copied."""
    moved = {name.removeprefix("restart_"): a for name, a in _displacement(state, delta).items()}
    return state._replace(**moved, inverse_jacobian=state.inverse_jacobian.copy(), levels=state.levels.copy(),
                          accumulators=state.accumulators.copy())  # fmt: skip


def _displacement(state, delta: np.ndarray) -> dict[str, np.ndarray]:
    """The state's positions, velocities and unknowns with the weighted vector ``delta`` added, by name."""
    moved, start = {}, 0
    for name, weight in _WEIGHTS.items():
        a = np.asarray(_field(state, name), dtype=float)
        part = delta[start : start + a.size].reshape(a.shape) / weight
        start += a.size
        moved[name] = a + part
    return moved


def floquet(
    A: float | None = None,
    B: float | None = None,
    mu_t: float | None = None,
    mu_f: float | None = None,
    *,
    period: int | None = None,
    krylov: int = 16,
    rtol: float = 1e-8,
    transient: int = 40,
    d0: float = 1e-6,
    tol: float = 1e-9,
    restart: xr.Dataset | RestartState | None = None,
    **simulate_kwargs,
) -> FloquetResult:
    """Leading Floquet multipliers of the periodic orbit a trajectory has settled on.

    The orbit's period N is ``period``, else the ``settle_period`` a trajectory run with ``settle=`` reports
    (from rest: ``transient`` periods are run with ``settle={"stop": False}``; from ``restart=`` a trajectory
    with that attribute, ``transient`` then ignored unless ``period`` is given, when it is run on for
    ``transient`` periods first). ValueError when no period is known or it is 0 (not periodic).

    Method: Arnoldi (:func:`arnoldi`, at most ``krylov`` vectors, fewer once the leading Ritz value's
    residual estimate is below ``rtol`` of its modulus) on the action of the N-period map's Jacobian at
    the state x, J v = (F(x + eps v) - F(x)) / eps, each evaluation one twin run of N periods through an
    exact restart; eps makes the perturbation's root mean square ``d0``. The state vector is the solver's
    whole state (every history level of positions, velocities / 2 pi and unknowns; the body frame for a
    free base), the start vector the smooth curvature kick :func:`lyapunov` starts its twin with. Both runs
    use ``tol`` (1e-9, for the reason :func:`lyapunov` does). The leading multiplier is the largest-modulus
    Ritz value; its kind is complex when its imaginary part exceeds its residual estimate. Cost: one run
    of N periods per Krylov vector plus one (measured for a P1: 8 vectors at n = 16, 12 at n = 64), against
    ``align + periods`` twin periods for :func:`lyapunov`; the twins run on the kernel's state
    (``simulate._advance``, the same bits as through ``simulate``, without a Dataset a run).
    """
    if isinstance(d0, bool) or not isinstance(d0, (int, float)) or not (math.isfinite(d0) and d0 > 0):
        raise ValueError(f"d0 must be a positive finite number, got {d0!r}")
    if isinstance(krylov, bool) or not isinstance(krylov, (int, np.integer)) or krylov < 1:
        raise ValueError(f"krylov must be an integer >= 1, got {krylov!r}")
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not (math.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol must be a positive finite number, got {rtol!r}")
    if isinstance(transient, bool) or not isinstance(transient, (int, np.integer)) or transient < 0:
        raise ValueError(f"transient must be an integer >= 0, got {transient!r}")
    if period is not None and (
        isinstance(period, bool) or not isinstance(period, (int, np.integer)) or period < 1
    ):
        raise ValueError(
            f"period must be an integer >= 1 (the orbit's period in heave periods), got {period!r}"
        )
    for key in ("periods", "restart", "kappa0", "kappa_t0", "settle"):
        if key in simulate_kwargs:
            raise ValueError(f"{key} is not a simulate keyword floquet passes on")
    started = time.perf_counter()
    params = dict(A=A, B=B, mu_t=mu_t, mu_f=mu_f)
    kw = dict(simulate_kwargs, tol=tol)
    if restart is None:
        ref = simulate(**params, periods=max(transient, 1), settle=None if period else {"stop": False}, **kw)
    else:
        ref = restart.dataset if isinstance(restart, RestartState) else restart
        if period is not None and transient > 0:
            ref = simulate(**params, restart=ref, periods=transient, **kw)
    if period is None:
        found = int(ref.attrs.get("settle_period", 0) or 0)
        if found < 1:
            raise ValueError(
                "period: no periodic orbit known (the trajectory's settle_period is "
                f"{ref.attrs.get('settle_period', 'missing')!r}); pass period= or a trajectory run with "
                "settle="
            )
        period = found
    ref = RestartState.of(ref).dataset
    kw.setdefault("save_every", int(ref.attrs["steps_per_period"]))
    mapped = simulate(restart=ref, periods=int(period), **kw)
    x = _state_vector(ref)
    fx = _state_vector(mapped)
    eps = d0 * math.sqrt(x.size)

    # each twin on the kernel's state (simulate._advance: simulate's steps bit for bit, no Dataset a call)
    values, nsteps = _plan(ref, periods=int(period), **kw)
    base = RestartState(ref).solver_state()

    def apply(v):
        twin = _advance(values, nsteps, _displaced_state(base, eps * v), kw.get("progress"))
        return (_state_vector(twin) - fx) / eps

    v0 = _state_vector(_perturbed(ref, 1.0)) - x
    eig = arnoldi(apply, v0, int(krylov), rtol=rtol)
    lead = complex(eig.values[0])
    kind, angle = _leading_kind(lead, float(eig.residuals[0]))
    modulus = abs(lead)
    exponent = math.log(modulus) / period if modulus > 0 else -math.inf
    return FloquetResult(eig.values, eig.residuals, modulus, kind, angle, int(period), exponent, float(d0),
                         mapped, time.perf_counter() - started)  # fmt: skip


# --- rotation number on the stroboscopic section (issue 13, item 4) -----------------------------------


def weighted_birkhoff(values) -> float:
    """The weighted Birkhoff average sum_k w_k f_k / sum_k w_k with the exponential bump
    w(t) = exp(-1 / (t (1 - t))), t_k = (k + 1) / (M + 1) (Das, Saiki, Sander and Yorke, "Quantitative
    quasiperiodicity", Nonlinearity 30, 4111, 2017): on a smooth quasi-periodic orbit it converges faster
    than any power of M, on a chaotic one like M^(-1/2), as the plain average does."""
    f = np.asarray(values, dtype=float).ravel()
    if f.size == 0:
        return math.nan
    t = np.arange(1, f.size + 1) / (f.size + 1)
    w = np.exp(-1.0 / (t * (1.0 - t)))
    return float(np.dot(w, f) / np.sum(w))


@dataclass(frozen=True)
class RotationResult:
    """Rotation number (turns per period) of a stroboscopic section around its centre; ``error`` the
    difference of the weighted averages over the two halves of the increments (0 for a locked orbit given
    its period, whose number is exactly p/N); ``samples`` the section points used."""

    rotation_number: float
    error: float
    first_half: float
    second_half: float
    samples: int


def rotation_number(points, *, period: int = 0) -> RotationResult:
    """Rotation number of stroboscopic section points (rows (y, y_t) of successive periods).

    Each column is scaled by half its range, the centre is the points' mean (the period-1 centre the orbit
    turns around), and the angle of each point around it is taken counter-clockwise; the increments from
    one period to the next, mod 2 pi in [0, 2 pi), in turns, are averaged with :func:`weighted_birkhoff`.
    So the number is in [0, 1): a point turning clockwise by a small angle a per period gives 1 - a / 2 pi.
    ``error`` is |average over the first half of the increments - over the second half|, the estimate of
    its convergence. With ``period`` N >= 1 (a locked, period-N orbit) the last N + 1 points give
    exactly p / N, p = round(sum of the N increments / 2 pi), the centre the mean of the orbit's N points.
    NaN when there are fewer than 4 points (or N + 1 for a period) or a point sits on the centre.
    """
    P = np.asarray(points, dtype=float)
    if P.ndim != 2 or P.shape[1] != 2:
        raise ValueError(f"points must be an (M, 2) array of section points, got shape {P.shape}")
    if isinstance(period, bool) or not isinstance(period, (int, np.integer)) or period < 0:
        raise ValueError(f"period must be an integer >= 0 (0: not locked), got {period!r}")
    nan = RotationResult(math.nan, math.nan, math.nan, math.nan, int(P.shape[0]))
    if period:
        if P.shape[0] < period + 1:
            return nan
        P = P[-(period + 1) :]
    elif P.shape[0] < 4:
        return nan
    half = 0.5 * (np.max(P, axis=0) - np.min(P, axis=0))
    floor = float(np.max(half)) if np.max(half) > 0 else 1.0
    Q = P / np.where(half > 1e-14 * floor, half, floor)
    centre = Q[:-1].mean(axis=0) if period else Q.mean(axis=0)
    d = Q - centre
    if period == 1:
        return RotationResult(0.0, 0.0, 0.0, 0.0, int(P.shape[0]))
    if np.any(np.hypot(d[:, 0], d[:, 1]) <= 1e-12):
        return nan
    theta = np.arctan2(d[:, 1], d[:, 0])
    turns = np.mod(np.diff(theta), 2.0 * math.pi) / (2.0 * math.pi)
    if period:
        p = round(float(np.sum(turns)))
        return RotationResult(p / period, 0.0, p / period, p / period, int(P.shape[0]))
    m = turns.size // 2
    first, second = weighted_birkhoff(turns[:m]), weighted_birkhoff(turns[-m:])
    return RotationResult(weighted_birkhoff(turns), abs(first - second), first, second, int(P.shape[0]))


def section(trajectory: xr.Dataset, periods: int | None = None) -> np.ndarray:
    """The free end's (y, y_t) at the integer times of a trajectory (its trailing ``periods`` + 1 of them),
    oldest first: the stroboscopic section :func:`rotation_number` takes."""
    t = np.asarray(trajectory["t"].values, dtype=float)
    whole = np.abs(t - np.round(t)) < 1e-9
    idx = np.nonzero(whole)[0]
    if periods is not None:
        idx = idx[-(int(periods) + 1) :]
    return np.column_stack([trajectory["y"].values[idx, -1], trajectory["y_t"].values[idx, -1]]).astype(float)


# --- the state class (issue 13, item 3) -------------------------------------------------------------------

#: the cube's ``dynamics`` flag (0: not classified, what a point not yet written reads)
DYNAMICS_CLASSES = ("not_classified", "periodic", "quasiperiodic", "chaotic", "unsettled", "failed")
#: lambda_1 further than this many standard errors above the torus allowance is chaos
SIGMAS = 3.0
#: the weighted Birkhoff averages of the two halves agree within this on a torus (see docs/analysis.md)
ROTATION_TOL = 1e-4


def zero_allowance(periods: int) -> float:
    """How far above 0 a zero exponent's finite-time estimate can lie: on a torus a separation grows at
    most linearly (shear along the torus), so after P periods the mean log growth is ln(P) / P."""
    return math.log(periods) / periods


def classify(period: int, lyapunov: float, lyapunov_error: float, rotation_error: float, periods: int) -> str:
    """The state class from the point's period, lambda_1 +- its error over ``periods`` periods and the
    rotation number's convergence (a name of :data:`DYNAMICS_CLASSES`):

    - ``periodic``: period > 0 (the stroboscopic returns say so; lambda_1 is not needed);
    - ``chaotic``: lambda_1 > SIGMAS error + ln(P) / P (positive beyond its interval and beyond what
      the linear growth on a torus gives over P periods);
    - ``quasiperiodic``: |lambda_1| <= SIGMAS error + ln(P) / P and the rotation number converged (the two
      halves' weighted Birkhoff averages agree within ROTATION_TOL);
    - ``unsettled``: anything else (lambda_1 clearly negative while not periodic: still converging, or a
      period above the tested ones; or lambda_1 = 0 but no convergent rotation number);
    - ``failed``: lambda_1 is NaN (the twin runs failed).
    """
    if period > 0:
        return "periodic"
    if not (math.isfinite(lyapunov) and math.isfinite(lyapunov_error)):
        return "failed"
    band = SIGMAS * lyapunov_error + zero_allowance(periods)
    if lyapunov > band:
        return "chaotic"
    if abs(lyapunov) <= band and math.isfinite(rotation_error) and rotation_error < ROTATION_TOL:
        return "quasiperiodic"
    return "unsettled"


@dataclass(frozen=True)
class DynamicsSummary:
    """What :func:`characterise` found for one trajectory: the class (a :data:`DYNAMICS_CLASSES` name),
    the period it was given, the Lyapunov result (None when not computed or failed), the Floquet result
    (periodic states; None otherwise or when its runs failed) and the rotation number."""

    dynamics: str
    period: int
    lyapunov: LyapunovResult | None
    floquet: FloquetResult | None
    rotation: RotationResult
    lyapunov_periods: int


def characterise(
    trajectory: xr.Dataset,
    *,
    period: int,
    window: int,
    lyapunov_periods: int = 50,
    with_lyapunov: bool = False,
    krylov: int = 16,
) -> DynamicsSummary:
    """Class, rotation number and Floquet multipliers of the state a trajectory ends in (what a sweep with
    ``dynamics: {floquet: true}`` stores for each point; the same call gives the same bits).

    ``period`` is the trajectory's period N over its last ``window`` periods (0: not periodic; a sweep passes
    its cube's ``period``, i.e. ``foilsweep.analysis.periodicity(trajectory, window).period``).

    - Periodic (N > 0): :func:`floquet` from the final state with ``period=N``; the rotation number is
      exactly p / N from the last N + 1 section points; lambda_1 only ``with_lyapunov``.
    - Not periodic: :func:`lyapunov` from the final state (``transient=0``, ``lyapunov_periods``, blocks
      min(5, P); the call a ``dynamics: {lyapunov: true}`` sweep makes), the rotation number from the
      section of the last ``window`` periods followed by the Lyapunov reference's ``align + periods`` more
      (one trajectory, continued by exact restarts), and :func:`classify`.

    A ConvergenceError of the twin runs leaves that result None (a non-periodic state is then ``failed``).
    """
    from .errors import ConvergenceError

    period = int(period)
    points = section(trajectory, window)
    lyap = None
    if with_lyapunov or period == 0:
        try:
            lyap = lyapunov(restart=trajectory, transient=0, periods=lyapunov_periods,
                            blocks=min(5, lyapunov_periods))  # fmt: skip
        except ConvergenceError:
            lyap = None
    fl = None
    if period > 0:
        try:
            fl = floquet(restart=trajectory, period=period, transient=0, krylov=krylov)
        except ConvergenceError:
            fl = None
        rotation = rotation_number(points, period=period)
        return DynamicsSummary("periodic", period, lyap, fl, rotation, int(lyapunov_periods))
    if lyap is not None:
        points = np.concatenate([points, lyap.aligning_section()])
    rotation = rotation_number(points)
    if lyap is None:
        return DynamicsSummary("failed", period, None, None, rotation, int(lyapunov_periods))
    state = classify(period, lyap.lyapunov, lyap.lyapunov_error, rotation.error, lyapunov_periods)
    return DynamicsSummary(state, period, lyap, None, rotation, int(lyapunov_periods))
