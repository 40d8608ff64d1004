"""One trajectory of the heaved foil as a labelled ``xarray.Dataset`` (the public front of the kernel)."""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from datetime import datetime, timezone
from typing import NamedTuple

import numpy as np
import xarray as xr
from threadpoolctl import ThreadpoolController

from . import parameters
from .errors import ConvergenceError
from .kernel import _stepper as stepper
from .kernel._broyden import (
    FAR_FROM_ROOT,
    JUMPED,
    NOT_FINITE,
    OK,
    RESIDUAL_LIMIT,
    SINGULAR,
    STALLED,
    THETA_JUMP,
)
from .metadata import REFERENCE, VERSION
from .parameters import default_save_every
from .resources import available_memory, format_bytes, trajectory_bytes
from .restart import RESTART_FIELDS, RestartState, SolverState
from .settle import SettleMonitor, check_settle, settle_attrs

ArrayLike = np.ndarray | Callable[[np.ndarray], np.ndarray] | None

__all__ = ["RestartState", "default_save_every", "simulate"]

# simulate()'s defaults under their older names (the declaration in foilsweep.parameters is the source)
DEFAULT_N = parameters.by_name()["n"].default
DEFAULT_STEPS_PER_PERIOD = parameters.by_name()["steps_per_period"].default
DEFAULT_FRICTION_EPS = parameters.by_name()["friction_eps"].default
DEFAULT_TOL = parameters.by_name()["tol"].default
MAX_ITERATIONS = 60
STALL_AFTER = 12
MAX_SUBDIVISION = 4  # a step that fails is retried as 2, 4, 8, 16 substeps

_FIELDS = {
    "x": ("horizontal position", "1"),
    "y": ("vertical position", "1"),
    "x_t": ("horizontal velocity", "1"),
    "y_t": ("vertical velocity", "1"),
    "kappa": ("curvature", "1"),
    "tension": ("tension", "1"),
}
_SCALARS = {
    "power": (
        "input power of the leading edge: heave force y_t(0,t) (B kappa_s(0,t) at theta(0) = 0) plus "
        "moment theta_t(0,t)",
        "1",
    ),
    "work": ("input work integrated from the first step", "1"),
    "dissipation": ("energy dissipated by friction, integrated from the first step", "1"),
    "kinetic_energy": ("kinetic energy", "1"),
    "bending_energy": ("bending energy", "1"),
    "residual": ("scaled residual max|kappa_new - kappa| B/ca of the accepted iterate", "1"),
    "leading_edge_angle": ("tangent angle theta(0,t) at the leading edge", "rad"),
}
_INTS = {
    "iterations": ("quasi-Newton iterations of the saved step", "1"),
    "residual_evaluations": ("residual evaluations of the saved step", "1"),
    "regularised": ("steps since the previous save in which the friction regularisation acted", "1"),
    "substeps": ("substeps taken since the previous save by steps that had to be subdivided", "1"),
}


def _on_nodes(name: str, value: ArrayLike, s: np.ndarray) -> np.ndarray:
    if value is None:
        return np.zeros_like(s)
    if callable(value):
        try:
            arr = value(s.copy())
        except Exception as exc:  # noqa: BLE001 - the user's function: say whose error it is
            raise ValueError(f"{name}: the callable raised {type(exc).__name__}: {exc}") from exc
    else:
        arr = value
    if isinstance(arr, (str, bytes)):
        raise ValueError(f"{name} must be a callable of s or numbers on the {s.size} nodes, got {arr!r}")
    try:
        arr = np.asarray(arr, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} must be a callable of s or numbers on the {s.size} nodes, got {type(arr).__name__} "
            f"({exc})"
        ) from None
    if arr.ndim == 0:
        arr = np.full_like(s, float(arr))
    if arr.shape != s.shape:
        raise ValueError(f"{name} must have {s.size} values (one per node s_j = j/n), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite on every node")
    return arr


def simulate(
    A: float | None = None,
    B: float | None = None,
    mu_t: float | None = None,
    mu_f: float | None = None,
    base: str | None = None,
    periods: float = 20,
    n: int | None = None,
    steps_per_period: int | None = None,
    kappa0: ArrayLike = None,
    kappa_t0: ArrayLike = None,
    restart: xr.Dataset | RestartState | None = None,
    save_every: int | None = None,
    friction_eps: float | None = None,
    tol: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    settle: dict | bool | None = None,
    leading_edge: str | None = None,
    pitch: float | None = None,
    pitch_phase: float | None = None,
) -> xr.Dataset:
    """Simulate the heaved foil and return the trajectory.

    Parameters
    ----------
    A, B, mu_t, mu_f
        Heave amplitude, bending rigidity, transverse and tangential friction (nondimensional, heave
        period 1). ``mu_f=None`` means ``mu_f = mu_t``. With ``restart`` any of them left ``None`` is taken
        from the earlier run; a changed value makes the run a continuation step from that state.
    base
        ``"fixed"`` (X0 = 0) or ``"free"`` (X0 from zero horizontal force at the leading edge,
        T(0) cos theta(0) + B kappa_s(0) sin theta(0) = 0, the paper's T(0) = 0 while theta(0) = 0).
        Default ``"fixed"`` (or the restart's).
    periods
        Heave periods to simulate (``periods * steps_per_period`` must be a whole number of steps).
    n, steps_per_period
        Arclength intervals (nodes s_j = j/n) and time steps per period. Defaults 64 and 400.
    kappa0, kappa_t0
        Initial curvature and its rate: callables of s or arrays on the n+1 nodes; default 0. The
        initial leading-edge velocity is the heave's, 2 pi A, and X0'(0) = 0.
    restart
        A Dataset returned earlier (or its :class:`~foilsweep.restart.RestartState`, as a continuation
        sweep carries it): continue from its final state (the previous steps the BDF formulas
        need travel with it, with the quasi-Newton inverse Jacobian), so that concatenating the two along
        ``t`` is one trajectory.
    save_every
        Keep every k-th step; default: the largest divisor of steps_per_period not above spp/50.
    friction_eps
        Regularisation of the unit velocity, u/sqrt(|u|^2 + eps^2), with eps = friction_eps * 2 pi A
        (friction_eps itself when A = 0). 0 is the exact Coulomb law. Default 1e-3.
    tol
        The step is accepted when the next quasi-Newton correction is below ``tol`` times the distance of
        the iterate from the predictor (Milne's estimate of the step's truncation error), so the
        nonlinear-solve error stays a fixed fraction of the discretisation error. Default 1e-3.
    progress
        Optional callable ``progress(t, t_end)`` called every few periods.
    settle
        Stop once the state has settled, with ``periods`` as the cap (None, the default: run all of
        ``periods``). ``True`` or a mapping of tolerances, keys and defaults in
        :data:`foilsweep.settle.SETTLE_DEFAULTS`: ``rtol`` (5e-4, bound on the distance from the periodic
        orbit over the trailing ``window`` periods, relative to the motion), ``drift`` (1e-5 per period,
        free base: -u_bar and P_bar), ``window`` (20), ``fit`` (10), ``max_period`` (20), ``class_rtol``
        (1e-3), ``min_periods`` (0), ``stop`` (True; False only monitors). The criterion is in
        :mod:`foilsweep.settle`; the result's attributes ``periods_run``, ``settled``, ``contraction``
        (|leading Floquet multiplier| of the orbit), ``settle_period``, ``settle_bound`` and
        ``settled_after`` say what it found. Needs whole and half periods saved and a restart at a whole
        period.
    leading_edge
        ``"clamped"`` (the default, or the restart's): theta(0, t) = pitch sin(2 pi t + pitch_phase);
        ``"pinned"``: torque-free, kappa(0, t) = 0, with theta(0, t) an unknown fixed by the moment
        condition (kappa0, if given, must be 0 at s = 0). The angle is saved as ``leading_edge_angle``.
    pitch, pitch_phase
        The clamp's pitching amplitude and its phase ahead of the heave (radians); default 0 (or the
        restart's). ``pitch=0`` is the paper's clamp, bit for bit; a pinned edge needs ``pitch=0``. A
        fresh pitching run starts straight at theta(0, 0) = pitch sin(pitch_phase), turning rigidly at
        2 pi pitch cos(pitch_phase); a fresh pinned one at angle 0, at rest in angle.

    Raises
    ------
    ValueError
        On a bad argument, naming it.
    ConvergenceError
        When a step's quasi-Newton solve does not converge (with t, the step and the parameters).

    Every argument's type, default and bounds are declared once, in :mod:`foilsweep.parameters`.
    """
    values, nsteps, settle, prev = _prepare(locals(), restart, kappa0, kappa_t0, settle)
    n, steps_per_period, save_every = values["n"], values["steps_per_period"], values["save_every"]
    dt = 1.0 / steps_per_period
    eps = _regularisation(values)
    s = np.linspace(0.0, 1.0, n + 1)

    start = _initial_state(values, prev, kappa0, kappa_t0, s, dt)
    out = _allocate(start, nsteps, save_every, n)
    done, isave, monitor, verdict = _step(values, settle, start, out, nsteps, dt, eps, progress)
    nsteps = done
    fields, scalars, ints = out
    if isave < fields.shape[0]:  # stopped early: keep what was computed
        fields, scalars, ints = fields[:isave].copy(), scalars[:isave].copy(), ints[:isave].copy()
    t_end = start.t + nsteps * dt
    t = _time_axis(start, nsteps, save_every, steps_per_period)
    attrs = _attributes(values, dt, eps, start.t)
    attrs.update(settle_attrs(settle, verdict, nsteps / steps_per_period, monitor))
    return _dataset(t, s, fields, scalars, ints, attrs, start, start.k + nsteps, t_end, prev)


def _prepare(arguments: dict, restart, kappa0, kappa_t0, settle):
    """simulate's arguments (its locals, before any other name is bound) resolved against the restart and
    checked: the values, the run's length in steps, the settle options and the restart's checked state."""
    given = {p.name: arguments[p.name] for p in parameters.declared() if p.name in arguments}
    given, prev = _resolve_restart(given, restart, kappa0, kappa_t0)
    values, nsteps, settle = _validate(given, settle, prev)
    return values, nsteps, settle, prev


def _regularisation(values: dict) -> float:
    """The friction law's eps: friction_eps times the heave's velocity scale 2 pi A (1 when A = 0)."""
    A = values["A"]
    return values["friction_eps"] * (2.0 * math.pi * A if A > 0 else 1.0)


# ------------------------------------------------------------------ many short runs (Lyapunov twins)


def _plan(restart, **kwargs) -> tuple[dict, int]:
    """The checked values and steps of ``simulate(restart=restart, **kwargs)`` (no settle, no initial
    shape): what :func:`_advance` runs. ValueError as simulate's for a bad argument."""
    bound = inspect.signature(simulate).bind(restart=restart, **kwargs)
    bound.apply_defaults()
    values, nsteps, _, _ = _prepare(bound.arguments, restart, None, None, None)
    return values, nsteps


def _advance(values: dict, nsteps: int, state: SolverState, progress=None) -> SolverState:
    """The solver state ``nsteps`` steps after ``state``, run with the ``values`` of :func:`_plan`: the
    steps of ``simulate(restart=state, ...)`` bit for bit (the same kernel calls on the same arrays), without
    its trajectory, attributes or restart checks. For loops of many short runs from states the kernel itself
    made (``dynamics.lyapunov``'s reference and twin, one period a call), where building and checking the
    Datasets was about 10 ms a call: half of a Lyapunov run at n = 32, 200 steps a period. ``state.attrs``
    is passed on unchanged (its restart_step / restart_t are the input's; ``step`` and ``t`` are the truth).
    ``progress`` as simulate's. ConvergenceError as simulate's."""
    n, steps_per_period, save_every = values["n"], values["steps_per_period"], values["save_every"]
    dt = 1.0 / steps_per_period
    start = _initial_state(values, state, None, None, None, dt)
    out = _allocate(start, nsteps, save_every, n)
    done, _, _, _ = _step(values, None, start, out, nsteps, dt, _regularisation(values), progress)
    return SolverState(state.attrs, start.position, start.velocity, start.unknowns, start.inverse_jacobian,
                       start.levels, start.accumulators, start.k + done, start.t + done * dt)  # fmt: skip


def _state_dataset(state: SolverState) -> xr.Dataset:
    """A SolverState as the restart Dataset ``simulate(restart=)`` takes (its restart_* variables, its
    attributes with restart_step and restart_t at the state's)."""
    attrs = dict(state.attrs, restart_step=int(state.step), restart_t=float(state.t))
    data = {name: (_RESTART_DIMS[name], a) for name, a in _restart_arrays(state).items()}
    return xr.Dataset(data, attrs=attrs)


# ------------------------------------------------------------------------------------------ the steps


def _resolve_restart(given: dict, restart, kappa0, kappa_t0) -> tuple[dict, SolverState | None]:
    """The arguments with a restart's values filled in (its parameters where left None, its
    discretisation, which must not change), and its checked state; None without a restart."""
    declared = parameters.declared()
    if restart is None:
        for p in declared:
            if p.name in given and p.on_restart == "inherit" and p.default is None and p.same_as is None:
                if given[p.name] is None:
                    raise ValueError(f"{p.name} is required (no restart given)")
        return given, None
    prev = (restart if isinstance(restart, RestartState) else RestartState(restart)).solver_state()
    attrs = prev.attrs
    out = dict(given)
    for p in declared:
        if p.name not in given:
            continue
        value = given[p.name]
        if p.on_restart == "inherit" and value is None:
            if p.same_as is not None:  # mu_f=None follows a changed mu_t, else keeps the restart's
                out[p.name] = attrs[p.name] if given[p.same_as] is None else None
            else:
                out[p.name] = attrs.get(p.name, p.default)
        elif p.on_restart == "match":
            # (a state from before a since_older parameter existed has its default)
            had = attrs[p.name] if not p.since_older else attrs.get(p.name, p.default)
            if value is not None and value != had:
                what = "leading edge" if p.name == "leading_edge" else "discretisation"
                raise ValueError(
                    f"{p.name}={value!r} differs from the restart's {had!r}; a restart continues the same "
                    f"{what}"
                )
            out[p.name] = had
    if kappa0 is not None or kappa_t0 is not None:
        raise ValueError("kappa0/kappa_t0 cannot be combined with restart (the state comes from restart)")
    return out, prev


def _validate(given: dict, settle, prev: SolverState | None) -> tuple[dict, int, dict | None]:
    """Every argument checked (the declaration's bounds and rules, settle's needs, the memory the run
    takes): the values with defaults filled in, the run's length in steps and the settle options."""
    values = parameters.check_arguments(given)
    steps_per_period, save_every = values["steps_per_period"], values["save_every"]
    nsteps = parameters.run_steps(values["periods"], steps_per_period)
    settle = check_settle(settle)
    if settle is not None:
        if steps_per_period % (2 * save_every) != 0:
            raise ValueError(
                f"settle needs the state at every half period: save_every={save_every} must divide "
                f"steps_per_period/2 = {steps_per_period / 2:g}"
            )
        if prev is not None and prev.step % steps_per_period != 0:
            raise ValueError(f"settle needs a restart at a whole period; the restart ends at t={prev.t:.6g}")
    k_first = 0 if prev is None else prev.step
    saved = (k_first + nsteps) // save_every - k_first // save_every + (prev is None)
    _check_memory(
        values["n"], saved, values["base"] == "free", values["periods"], steps_per_period, save_every
    )
    return values, nsteps, settle


class _Start(NamedTuple):
    """The solver's state at the first step of this call (fresh, or the restart's) and the row a fresh run
    saves at t = 0."""

    position: np.ndarray
    velocity: np.ndarray
    unknowns: np.ndarray
    levels: np.ndarray
    inverse_jacobian: np.ndarray
    accumulators: np.ndarray
    k: int
    t: float
    first: tuple | None
    need_fd: bool


def _initial_state(values: dict, prev: SolverState | None, kappa0, kappa_t0, s, dt) -> _Start:
    if prev is not None:
        return _Start(prev.position.copy(), prev.velocity.copy(), prev.unknowns.copy(), prev.levels.copy(),
                      prev.inverse_jacobian.copy(), prev.accumulators.copy(), prev.step, prev.t, None,
                      False)  # fmt: skip
    n, A = values["n"], values["A"]
    m = n + 1 if values["base"] == "free" else n
    k0 = _on_nodes("kappa0", kappa0, s)
    kt0 = _on_nodes("kappa_t0", kappa_t0, s)
    pinned = values["leading_edge"] == "pinned"
    if pinned and (k0[0] != 0.0 or kt0[0] != 0.0):
        raise ValueError(
            f"kappa0 and kappa_t0 must be 0 at s = 0 for a pinned leading edge (kappa(0) = 0), got "
            f"{k0[0]!r} and {kt0[0]!r}"
        )
    pitch, phase = values["pitch"], values["pitch_phase"]
    theta0, theta0_t = pitch * math.sin(phase), 2.0 * math.pi * pitch * math.cos(phase)
    hist_pos = np.zeros((2, 2, n + 1))
    hist_vel = np.zeros((2, 2, n + 1))
    stepper.initial_state(k0, kt0, 0.0, 0.0, 0.0, 2.0 * math.pi * A, theta0, theta0_t, hist_pos, hist_vel)
    hist_z = np.zeros((stepper.Z_LEVELS, m))
    hist_z[0, :n] = k0[:n]
    hist_z[1, :n] = k0[:n] - dt * kt0[:n]  # so the first predictor is kappa0 + dt kappa_t0
    if pinned:  # unknown 0 is the angle theta(0): 0 and at rest at the start
        hist_z[:2, 0] = 0.0
    nhist = np.array([1, 2], dtype=np.int64)
    first = _initial_snapshot(hist_pos, hist_vel, k0, values["B"], theta0)
    # a fresh inverse Jacobian on the first step
    return _Start(hist_pos, hist_vel, hist_z, nhist, np.zeros((m, m)), np.zeros(stepper.N_ACC), 0, 0.0, first,
                  True)  # fmt: skip


def _allocate(start: _Start, nsteps: int, save_every: int, n: int) -> tuple[np.ndarray, ...]:
    """One allocation for everything saved (row 0 is the initial state of a fresh run): no copies later."""
    nsave_total = (start.k + nsteps) // save_every - start.k // save_every
    extra = 0 if start.first is None else 1
    fields = np.empty((nsave_total + extra, 6, n + 1))
    scalars = np.empty((nsave_total + extra, stepper.N_SCALARS))
    ints = np.zeros((nsave_total + extra, stepper.N_INTS), dtype=np.int64)
    if start.first is not None:
        fields[0], scalars[0] = start.first
    return fields, scalars, ints


@functools.cache
def _blas() -> ThreadpoolController:
    """The process's BLAS libraries, found once. Finding them scans every loaded shared library, about 3 ms
    with numba loaded, and ``threadpool_limits`` did that on every call: about 8 % of a Lyapunov run at paper
    numerics, which makes two simulate calls a period. numba's LAPACK is scipy's: loaded before the scan."""
    import scipy.linalg  # noqa: F401

    return ThreadpoolController()


def _step(values, settle, start: _Start, out, nsteps, dt, eps, progress):
    """The chunked loop: the kernel steps a chunk at a time (a few calls, so that progress can be shown and
    Ctrl-C honoured; never Python per step), the settle monitor judging each period. Returns the steps
    done, the rows saved, the monitor and its last verdict."""
    fields, scalars, ints = out
    free = values["base"] == "free"
    pinned = values["leading_edge"] == "pinned"
    pitch, pitch_phase = values["pitch"], values["pitch_phase"]
    n, steps_per_period, save_every = values["n"], values["steps_per_period"], values["save_every"]
    A, B, mu_t, mu_f, tol = values["A"], values["B"], values["mu_t"], values["mu_f"], values["tol"]
    hist_pos, hist_vel, hist_z, nhist = start.position, start.velocity, start.unknowns, start.levels
    H, acc = start.inverse_jacobian, start.accumulators
    report = np.zeros(5)
    chunk = max(steps_per_period, (nsteps // 20) // steps_per_period * steps_per_period)
    monitor = verdict = None
    if settle is not None:
        chunk = steps_per_period  # judged at every period boundary
        monitor = SettleMonitor(settle, free, n, 2.0 * math.pi * A)
        now = np.stack([hist_pos[0, 0], hist_pos[0, 1], hist_vel[0, 0], hist_vel[0, 1]])
        monitor.push(_body_state(now, free), None, now[[1, 3], -1], math.nan, math.nan, np.ones(2))
    done = 0
    isave = 0 if start.first is None else 1
    t_end = start.t + nsteps * dt
    # The kernel's LAPACK calls are on 65 x 65 matrices: a multithreaded BLAS only adds overhead there, and
    # stalls badly when the other cores are busy (measured: np.linalg.inv at m = 65 took 7.9 ms instead of
    # 0.09 ms with a second process running; free runs 2-3x slower). One BLAS thread for the whole loop.
    with _blas().limit(limits=1, user_api="blas"):
        while done < nsteps:
            todo = min(chunk, nsteps - done)
            k = start.k + done
            nsaved = stepper.run(
                todo, k, start.need_fd and done == 0, dt, free, pinned, A, pitch, pitch_phase, B, mu_t, mu_f,
                eps, tol, MAX_ITERATIONS, STALL_AFTER, hist_pos, hist_vel, hist_z, nhist, H, acc, save_every,
                MAX_SUBDIVISION,
                fields[isave:], scalars[isave:], ints[isave:], report,
            )  # fmt: skip
            isave += nsaved
            if report[stepper.F_CODE] != OK:
                raise _convergence_error(report, values)
            done += todo
            if progress is not None:
                progress(start.t + done * dt, t_end)
            if monitor is not None and todo == steps_per_period:
                verdict = _judge(monitor, fields, scalars, isave, steps_per_period // save_every, free, n)
                if verdict.settled and settle["stop"]:
                    break
    return done, isave, monitor, verdict


#: what the kernel's failure codes (kernel._broyden) mean, in the ConvergenceError message
_FAILURES = {
    STALLED: "stalled",
    NOT_FINITE: "met a non-finite residual",
    SINGULAR: "met a singular Jacobian",
    FAR_FROM_ROOT: f"stopped far from a root (scaled residual above {RESIDUAL_LIMIT:g})",
    JUMPED: f"jumped to another root (the pinned edge's angle moved more than {THETA_JUMP:g} rad from its "
    "prediction in one step)",
}


def _convergence_error(report: np.ndarray, values: dict) -> ConvergenceError:
    """The kernel's failure report as the ConvergenceError that names where and with what it failed."""
    params = {p.name: values[p.name] for p in parameters.declared() if not p.protocol and p.name in values}
    why = _FAILURES.get(int(report[stepper.F_CODE]), "stalled")
    return ConvergenceError(
        f"quasi-Newton solve {why} at t={report[stepper.F_T]:.6g} "
        f"(step {int(report[stepper.F_STEP])}): "
        f"last correction {report[stepper.F_STEPSIZE]:.3g}, scaled residual "
        f"{report[stepper.F_RESIDUAL]:.3g}; parameters " + ", ".join(f"{k}={v}" for k, v in params.items()),
        t=float(report[stepper.F_T]),
        step=int(report[stepper.F_STEP]),
        residual=float(report[stepper.F_RESIDUAL]),
        parameters=params,
    )


def _time_axis(start: _Start, nsteps: int, save_every: int, steps_per_period: int) -> np.ndarray:
    """The saved times: every save_every-th step of this call, and t = 0 first for a fresh run."""
    k_saved = (np.arange(start.k // save_every + 1, (start.k + nsteps) // save_every + 1)) * save_every
    t = k_saved / steps_per_period
    if start.first is not None:
        t = np.concatenate([[0.0], t])
    return t


def _attributes(values: dict, dt: float, eps: float, t_start: float) -> dict:
    """The parameters and numerics as the trajectory's attributes (declaration order, with dt and the
    absolute friction regularisation beside what they derive from)."""
    attrs: dict = {}
    for name, value in values.items():
        attrs[name] = value
        if name == "steps_per_period":
            attrs["dt"] = dt
        elif name == "friction_eps":
            attrs["friction_eps_absolute"] = eps
    attrs["periods"] = attrs.pop("periods")  # last, where trajectories have always had it
    attrs["t_start"] = t_start
    return attrs


def _check_memory(n, saved, free, periods, steps_per_period, save_every) -> None:
    """Refuse a trajectory that would not fit memory before allocating it (numpy would raise a bare
    MemoryError, or the machine would swap)."""
    need = trajectory_bytes(n, saved, free)
    have = available_memory()
    if have is not None and need > have:
        raise ValueError(
            f"the trajectory would need about {format_bytes(need)} of memory but {format_bytes(have)} is "
            f"available: n={n}, periods={periods:g}, steps_per_period={steps_per_period}, "
            f"save_every={save_every} ({saved} saved steps); a smaller n or periods, or a larger save_every"
        )


def _body_state(fields: np.ndarray, free: bool) -> np.ndarray:
    """The state vector the settling criterion compares: y, y_t (and, free, x - x(0), x_t) on every node.
    ``fields`` rows are x, y, x_t, y_t (the first four of the saved fields)."""
    if free:
        return np.concatenate([fields[0] - fields[0, 0], fields[1], fields[2], fields[3]])
    return np.concatenate([fields[1], fields[3]])


def _judge(monitor, fields, scalars, isave, per_period, free, n):
    """Push the period that just ended (rows isave - per_period .. isave - 1) and judge settling."""
    rows = slice(isave - per_period, isave)
    end, mid = fields[isave - 1], fields[isave - 1 - per_period // 2]
    tip = fields[rows, :, -1]
    scale = 0.5 * (tip.max(axis=0) - tip.min(axis=0))[[1, 3]]
    power = float(np.mean(scalars[rows, stepper.S_POWER]))
    speed = math.nan
    if free:
        w = np.full(n + 1, 1.0 / n)
        w[0] = w[-1] = 0.5 / n
        speed = -float(np.mean(fields[rows, 2, :] @ w))
    monitor.push(_body_state(end, free), _body_state(mid, free), end[[1, 3], -1], speed, power, scale)
    return monitor.verdict()


def _initial_snapshot(hist_pos, hist_vel, kappa0, B, theta0):
    n1 = kappa0.size
    h = 1.0 / (n1 - 1)
    f = np.empty((6, n1))
    f[0], f[1] = hist_pos[0, 0], hist_pos[0, 1]
    f[2], f[3] = hist_vel[0, 0], hist_vel[0, 1]
    f[4] = kappa0
    f[5] = np.nan  # tension needs the acceleration, which the start does not give at t = 0
    w = np.full(n1, h)
    w[0] = w[-1] = 0.5 * h
    sc = np.empty(stepper.N_SCALARS)
    sc[stepper.S_POWER] = np.nan
    sc[stepper.S_WORK] = 0.0
    sc[stepper.S_DISSIPATION] = 0.0
    sc[stepper.S_KINETIC] = 0.5 * np.sum(w * (f[2] ** 2 + f[3] ** 2))
    sc[stepper.S_BENDING] = 0.5 * B * np.sum(w * kappa0**2)
    sc[stepper.S_RESIDUAL] = 0.0
    sc[stepper.S_THETA_LE] = theta0
    return f, sc


#: the dimensions of the restart_* variables (RESTART_FIELDS) in a trajectory
_RESTART_DIMS = {
    "restart_position": ("history", "component", "s"),
    "restart_velocity": ("history", "component", "s"),
    "restart_unknowns": ("zhistory", "unknown"),
    "restart_inverse_jacobian": ("unknown", "unknown_"),
    "restart_levels": ("level",),
    "restart_accumulators": ("accumulator",),
}


def _restart_arrays(state: _Start | SolverState) -> dict[str, np.ndarray]:
    """The state's arrays by their restart_* names (RESTART_FIELDS: the fields without the prefix)."""
    return {name: getattr(state, name.removeprefix("restart_")) for name in RESTART_FIELDS}


def _dataset(t, s, fields, scalars, ints, attrs, start: _Start, k_end, t_end, prev: SolverState | None):
    data = {}
    for i, (name, (long_name, units)) in enumerate(_FIELDS.items()):
        data[name] = (("t", "s"), fields[:, i, :], {"long_name": long_name, "units": units})
    for i, (name, (long_name, units)) in enumerate(_SCALARS.items()):
        data[name] = (("t",), scalars[:, i], {"long_name": long_name, "units": units})
    for i, (name, (long_name, units)) in enumerate(_INTS.items()):
        data[name] = (("t",), ints[:, i], {"long_name": long_name, "units": units})
    # the state the kernel left in the start's arrays: what restart= continues from (RestartState)
    state = {"long_name": "solver state for restart=", "units": "1"}
    for name, a in _restart_arrays(start).items():
        data[name] = (_RESTART_DIMS[name], a, state)
    coords = {
        "t": ("t", t, {"long_name": "time", "units": "heave periods"}),
        "s": ("s", s, {"long_name": "arclength from the leading edge", "units": "1"}),
    }
    history = f"{datetime.now(timezone.utc).isoformat(timespec='seconds')} foilsweep.simulate"
    if prev is not None:
        history = prev.attrs.get("history", "") + "\n" + history + " (restart)"
    attrs = dict(attrs)
    attrs.update(
        title="Heaved elastic foil in anisotropic Coulomb friction",
        source=f"foilsweep {VERSION}",
        foilsweep_version=VERSION,
        history=history,
        references=REFERENCE,
        restart_step=int(k_end),
        restart_t=float(t_end),
        t_origin=float(prev.attrs.get("t_origin", 0.0)) if prev is not None else 0.0,
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)
