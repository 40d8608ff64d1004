"""One trajectory of the heaved foil as a labelled ``xarray.Dataset`` (the public front of the kernel)."""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from datetime import datetime, timezone

import numpy as np
import xarray as xr
from threadpoolctl import threadpool_limits

from . import __version__
from .errors import ConvergenceError
from .kernel import _stepper as stepper
from .numerics import MIN_N, numerics_problems, trajectory_bytes
from .resources import available_memory, format_bytes
from .settle import SettleMonitor, check_settle, settle_attrs

ArrayLike = np.ndarray | Callable[[np.ndarray], np.ndarray] | None

DEFAULT_N = 64
DEFAULT_STEPS_PER_PERIOD = 400
DEFAULT_FRICTION_EPS = 1e-3
DEFAULT_TOL = 1e-3
MAX_ITERATIONS = 60
STALL_AFTER = 12
MAX_SUBDIVISION = 4  # a step that fails is retried as 2, 4, 8, 16 substeps

REFERENCE = (
    "X. Wang and S. Alben, Dynamics and locomotion of flexible foils in a frictional environment, "
    "Proc. R. Soc. A (2018)"
)

_FIELDS = {
    "x": ("horizontal position", "1"),
    "y": ("vertical position", "1"),
    "x_t": ("horizontal velocity", "1"),
    "y_t": ("vertical velocity", "1"),
    "kappa": ("curvature", "1"),
    "tension": ("tension", "1"),
}
_SCALARS = {
    "power": ("input power y_t(0,t) B kappa_s(0,t)", "1"),
    "work": ("input work integrated from the first step", "1"),
    "dissipation": ("energy dissipated by friction, integrated from the first step", "1"),
    "kinetic_energy": ("kinetic energy", "1"),
    "bending_energy": ("bending energy", "1"),
    "residual": ("scaled residual max|kappa_new - kappa| B/ca of the accepted iterate", "1"),
}
_INTS = {
    "iterations": ("quasi-Newton iterations of the saved step", "1"),
    "residual_evaluations": ("residual evaluations of the saved step", "1"),
    "regularised": ("steps since the previous save in which the friction regularisation acted", "1"),
    "substeps": ("substeps taken since the previous save by steps that had to be subdivided", "1"),
}


def _check_number(name: str, value, *, positive: bool = False, allow_none: bool = False) -> float | None:
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if not positive and value < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return value


def _check_int(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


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


def default_save_every(steps_per_period: int) -> int:
    """Largest divisor of ``steps_per_period`` not above steps_per_period/50 (about 50 saves a period)."""
    target = max(1, steps_per_period // 50)
    return max(d for d in range(1, target + 1) if steps_per_period % d == 0)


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
    restart: xr.Dataset | None = None,
    save_every: int | None = None,
    friction_eps: float | None = None,
    tol: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    settle: dict | bool | None = None,
) -> xr.Dataset:
    """Simulate the heaved foil and return the trajectory.

    Parameters
    ----------
    A, B, mu_t, mu_f
        Heave amplitude, bending rigidity, transverse and tangential friction (nondimensional, heave
        period 1). ``mu_f=None`` means ``mu_f = mu_t``. With ``restart`` any of them left ``None`` is taken
        from the earlier run; a changed value makes the run a continuation step from that state.
    base
        ``"fixed"`` (X0 = 0) or ``"free"`` (X0 from T(0, t) = 0). Default ``"fixed"`` (or the restart's).
    periods
        Heave periods to simulate (``periods * steps_per_period`` must be a whole number of steps).
    n, steps_per_period
        Arclength intervals (nodes s_j = j/n) and time steps per period. Defaults 64 and 400.
    kappa0, kappa_t0
        Initial curvature and its rate: callables of s or arrays on the n+1 nodes; default 0. The
        initial leading-edge velocity is the heave's, 2 pi A, and X0'(0) = 0.
    restart
        A Dataset returned earlier: continue from its final state (the previous steps the BDF formulas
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

    Raises
    ------
    ValueError
        On a bad argument, naming it.
    ConvergenceError
        When a step's quasi-Newton solve does not converge (with t, the step and the parameters).
    """
    prev = _restart_state(restart) if restart is not None else None
    given = {"A": A, "B": B, "mu_t": mu_t, "base": base, "n": n, "steps_per_period": steps_per_period}
    if prev is None:
        for key in ("A", "B", "mu_t"):
            if given[key] is None:
                raise ValueError(f"{key} is required (no restart given)")
    else:
        attrs = prev["attrs"]
        A = attrs["A"] if A is None else A
        B = attrs["B"] if B is None else B
        mu_t = attrs["mu_t"] if mu_t is None else mu_t
        if mu_f is None:
            mu_f = attrs["mu_f"] if given["mu_t"] is None else None
        for key, value in (("base", base), ("n", n), ("steps_per_period", steps_per_period)):
            if value is not None and value != attrs[key]:
                raise ValueError(
                    f"{key}={value!r} differs from the restart's {attrs[key]!r}; "
                    "a restart continues the same discretisation"
                )
        base, n, steps_per_period = attrs["base"], attrs["n"], attrs["steps_per_period"]
        if kappa0 is not None or kappa_t0 is not None:
            raise ValueError("kappa0/kappa_t0 cannot be combined with restart (the state comes from restart)")
    A = _check_number("A", A)
    B = _check_number("B", B, positive=True)
    mu_t = _check_number("mu_t", mu_t)
    mu_f = mu_t if mu_f is None else _check_number("mu_f", mu_f)
    base = "fixed" if base is None else base
    if base not in ("fixed", "free"):
        raise ValueError(f"base must be 'fixed' or 'free', got {base!r}")
    n = _check_int("n", DEFAULT_N if n is None else n, MIN_N)
    steps_per_period = _check_int(
        "steps_per_period", DEFAULT_STEPS_PER_PERIOD if steps_per_period is None else steps_per_period, 1
    )
    periods = _check_number("periods", periods, positive=True)
    nsteps = round(periods * steps_per_period)
    if abs(nsteps - periods * steps_per_period) > 1e-9 * max(1.0, nsteps):
        raise ValueError(
            f"periods * steps_per_period must be a whole number of steps, got {periods} * {steps_per_period}"
        )
    save_every = default_save_every(steps_per_period) if save_every is None else save_every
    save_every = _check_int("save_every", save_every, 1)
    for key, message in numerics_problems(steps_per_period=steps_per_period, save_every=save_every,
                                          nsteps=nsteps):  # fmt: skip
        raise ValueError(f"{key} {message}")
    friction_eps = _check_number(
        "friction_eps", DEFAULT_FRICTION_EPS if friction_eps is None else friction_eps
    )
    tol = _check_number("tol", DEFAULT_TOL if tol is None else tol, positive=True)
    settle = check_settle(settle)
    if settle is not None:
        if steps_per_period % (2 * save_every) != 0:
            raise ValueError(
                f"settle needs the state at every half period: save_every={save_every} must divide "
                f"steps_per_period/2 = {steps_per_period / 2:g}"
            )
        if prev is not None and prev["k"] % steps_per_period != 0:
            raise ValueError(
                f"settle needs a restart at a whole period; the restart ends at t={prev['t']:.6g}"
            )
    free = base == "free"
    k_first = 0 if prev is None else prev["k"]
    saved = (k_first + nsteps) // save_every - k_first // save_every + (prev is None)
    _check_memory(n, saved, free, periods, steps_per_period, save_every)
    dt = 1.0 / steps_per_period
    eps = friction_eps * (2.0 * math.pi * A if A > 0 else 1.0)
    s = np.linspace(0.0, 1.0, n + 1)
    m = n + 1 if free else n

    if prev is None:
        k0 = _on_nodes("kappa0", kappa0, s)
        kt0 = _on_nodes("kappa_t0", kappa_t0, s)
        hist_pos = np.zeros((2, 2, n + 1))
        hist_vel = np.zeros((2, 2, n + 1))
        stepper.initial_state(k0, kt0, 0.0, 0.0, 0.0, 2.0 * math.pi * A, hist_pos, hist_vel)
        hist_z = np.zeros((3, m))
        hist_z[0, :n] = k0[:n]
        hist_z[1, :n] = k0[:n] - dt * kt0[:n]  # so the first predictor is kappa0 + dt kappa_t0
        nhist = np.array([1, 2], dtype=np.int64)
        H = np.zeros((m, m))
        acc = np.zeros(stepper.N_ACC)
        k_start, t_start = 0, 0.0
        first = _initial_snapshot(hist_pos, hist_vel, k0, B)
        # a fresh inverse Jacobian on the first step
        need_fd = True
    else:
        hist_pos, hist_vel = prev["pos"].copy(), prev["vel"].copy()
        hist_z, H = prev["z"].copy(), prev["H"].copy()
        nhist, acc = prev["nhist"].copy(), prev["acc"].copy()
        k_start, t_start = prev["k"], prev["t"]
        first = None
        need_fd = False

    params = dict(A=A, B=B, mu_t=mu_t, mu_f=mu_f, base=base, n=n, steps_per_period=steps_per_period,
                  friction_eps=friction_eps, tol=tol)  # fmt: skip

    nsave_total = (k_start + nsteps) // save_every - k_start // save_every
    # one allocation for everything saved (row 0 is the initial state of a fresh run): no copies later
    extra = 0 if first is None else 1
    fields = np.empty((nsave_total + extra, 6, n + 1))
    scalars = np.empty((nsave_total + extra, stepper.N_SCALARS))
    ints = np.zeros((nsave_total + extra, stepper.N_INTS), dtype=np.int64)
    if first is not None:
        fields[0], scalars[0] = first
    report = np.zeros(5)
    # a few calls so that progress can be shown and Ctrl-C honoured; never Python per step
    chunk = max(steps_per_period, (nsteps // 20) // steps_per_period * steps_per_period)
    monitor = verdict = None
    if settle is not None:
        chunk = steps_per_period  # judged at every period boundary
        monitor = SettleMonitor(settle, free, n, 2.0 * math.pi * A)
        now = np.stack([hist_pos[0, 0], hist_pos[0, 1], hist_vel[0, 0], hist_vel[0, 1]])
        monitor.push(_body_state(now, free), None, now[[1, 3], -1], math.nan, math.nan, np.ones(2))
    done = 0
    isave = extra
    t_end = t_start + nsteps * dt
    # The kernel's LAPACK calls are on 65 x 65 matrices: a multithreaded BLAS only adds overhead there, and
    # stalls badly when the other cores are busy (measured: np.linalg.inv at m = 65 took 7.9 ms instead of
    # 0.09 ms with a second process running; free runs 2-3x slower). One BLAS thread for the whole loop.
    with threadpool_limits(limits=1, user_api="blas"):
        while done < nsteps:
            todo = min(chunk, nsteps - done)
            k = k_start + done
            nsaved = stepper.run(
                todo, k, need_fd and done == 0, dt, free, A, B, mu_t, mu_f, eps, tol, MAX_ITERATIONS,
                STALL_AFTER, hist_pos, hist_vel, hist_z, nhist, H, acc, save_every, MAX_SUBDIVISION,
                fields[isave:], scalars[isave:], ints[isave:], report,
            )  # fmt: skip
            isave += nsaved
            if report[stepper.F_CODE] != 0:
                why = {2: "met a non-finite residual", 3: "met a singular Jacobian"}.get(
                    int(report[stepper.F_CODE]), "stalled"
                )
                raise ConvergenceError(
                    f"quasi-Newton solve {why} at t={report[stepper.F_T]:.6g} "
                    f"(step {int(report[stepper.F_STEP])}): "
                    f"last correction {report[stepper.F_STEPSIZE]:.3g}, scaled residual "
                    f"{report[stepper.F_RESIDUAL]:.3g}; parameters "
                    + ", ".join(f"{k}={v}" for k, v in params.items()),
                    t=float(report[stepper.F_T]),
                    step=int(report[stepper.F_STEP]),
                    residual=float(report[stepper.F_RESIDUAL]),
                    parameters=params,
                )
            done += todo
            if progress is not None:
                progress(t_start + done * dt, t_end)
            if monitor is not None and todo == steps_per_period:
                verdict = _judge(monitor, fields, scalars, isave, steps_per_period // save_every, free, n)
                if verdict.settled and settle["stop"]:
                    break
    nsteps = done
    if isave < fields.shape[0]:  # stopped early: keep what was computed
        fields, scalars, ints = fields[:isave].copy(), scalars[:isave].copy(), ints[:isave].copy()
    t_end = t_start + nsteps * dt

    k_saved = (np.arange(k_start // save_every + 1, (k_start + nsteps) // save_every + 1)) * save_every
    t = k_saved / steps_per_period
    if first is not None:
        t = np.concatenate([[0.0], t])
    attrs = {
        "A": A, "B": B, "mu_t": mu_t, "mu_f": mu_f, "base": base, "n": n,
        "steps_per_period": steps_per_period, "dt": dt, "save_every": save_every,
        "friction_eps": friction_eps, "friction_eps_absolute": eps, "tol": tol,
        "periods": periods, "t_start": t_start,
    }  # fmt: skip
    attrs.update(settle_attrs(settle, verdict, nsteps / steps_per_period, monitor))
    return _dataset(t, s, fields, scalars, ints, attrs, hist_pos, hist_vel, hist_z, nhist, H, acc,
                    k_start + nsteps, t_end, prev)  # fmt: skip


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


def _initial_snapshot(hist_pos, hist_vel, kappa0, B):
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
    return f, sc


_RESTART_FIELDS = (
    "restart_position",
    "restart_velocity",
    "restart_unknowns",
    "restart_inverse_jacobian",
    "restart_levels",
    "restart_accumulators",
)


def _restart_state(ds: xr.Dataset) -> dict:
    """The solver state of ``restart``, every field and attribute checked against the others before any
    of it reaches the compiled kernel (which trusts shapes: a wrong one writes past its arrays)."""
    if not isinstance(ds, xr.Dataset) or "restart_position" not in ds:
        raise ValueError(
            "restart must be a Dataset returned by foilsweep.simulate (it has no restart_* state)"
        )
    missing = [f for f in _RESTART_FIELDS if f not in ds]
    if missing:
        raise ValueError(f"restart is missing {', '.join(missing)}; pass a Dataset returned by simulate")
    if any("t" in ds[f].dims for f in _RESTART_FIELDS):
        raise ValueError(
            "restart has a 't' dimension on its restart_* state: it looks like trajectories joined with "
            "xr.concat (their states stacked, their attributes the first's). Pass the Dataset the last "
            "simulate() call returned (restart=b, not xr.concat([a, b], 't'))"
        )
    attrs = dict(ds.attrs)
    for key in ("A", "B", "mu_t", "mu_f", "base", "n", "steps_per_period", "restart_step", "restart_t"):
        if key not in attrs:
            raise ValueError(f"restart.attrs[{key!r}] is missing; pass a Dataset returned by simulate")
    for key in ("n", "steps_per_period", "restart_step"):
        value = attrs[key]
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral,)):
            raise ValueError(f"restart.attrs[{key!r}] must be an integer, got {value!r}")
    if attrs["base"] not in ("fixed", "free"):
        raise ValueError(f"restart.attrs['base'] must be 'fixed' or 'free', got {attrs['base']!r}")
    n, spp, k = int(attrs["n"]), int(attrs["steps_per_period"]), int(attrs["restart_step"])
    if n < MIN_N or spp < 1 or k < 0:
        raise ValueError(
            f"restart.attrs: n ({n}) must be >= {MIN_N}, steps_per_period ({spp}) >= 1, "
            f"restart_step ({k}) >= 0"
        )
    for key in ("A", "B", "mu_t", "mu_f", "restart_t"):
        _check_number(f"restart.attrs[{key!r}]", attrs[key], positive=key == "B")
    t = float(attrs["restart_t"])
    origin = attrs.get("t_origin", 0.0)
    if not math.isclose(t, float(origin) + k / spp, rel_tol=1e-9, abs_tol=1e-9):
        raise ValueError(
            f"restart.attrs: restart_t ({t!r}) is not restart_step / steps_per_period ({k} / {spp}); "
            "the attributes were edited or belong to another run"
        )
    if "t" in ds.coords and ds.sizes.get("t", 0) and float(ds["t"].values[-1]) > t + 1e-9:
        raise ValueError(
            f"restart's saved times go past its restart state (t = {float(ds['t'].values[-1]):g} > "
            f"restart_t = {t:g}): it looks like trajectories joined with xr.concat. Pass the Dataset the "
            "last simulate() call returned"
        )
    m = n + 1 if attrs["base"] == "free" else n
    expected = {
        "restart_position": (2, 2, n + 1),
        "restart_velocity": (2, 2, n + 1),
        "restart_unknowns": (3, m),
        "restart_inverse_jacobian": (m, m),
        "restart_levels": (2,),
        "restart_accumulators": (stepper.N_ACC,),
    }
    arrays = {}
    for name, shape in expected.items():
        values = ds[name].values
        if values.shape != shape:
            raise ValueError(
                f"restart.{name} has shape {values.shape}, but n = {n} and base = {attrs['base']!r} in its "
                f"attributes need {shape}; the state and attributes do not belong together"
            )
        kind = "i" if name == "restart_levels" else "f"
        if values.dtype.kind not in ("iu" if kind == "i" else "fiu"):
            raise ValueError(
                f"restart.{name} must hold {'integers' if kind == 'i' else 'numbers'}, got {values.dtype}"
            )
        if kind == "f" and not np.all(np.isfinite(values)):
            raise ValueError(f"restart.{name} holds non-finite values")
        arrays[name] = np.array(values, dtype=np.int64 if kind == "i" else float)
    levels = arrays["restart_levels"]
    if not (1 <= levels[0] <= 2 and 1 <= levels[1] <= 3):
        raise ValueError(f"restart.restart_levels must be within [1, 2] and [1, 3], got {levels.tolist()}")
    return {
        "attrs": attrs,
        "pos": arrays["restart_position"],
        "vel": arrays["restart_velocity"],
        "z": arrays["restart_unknowns"],
        "H": arrays["restart_inverse_jacobian"],
        "nhist": levels,
        "acc": arrays["restart_accumulators"],
        "k": k,
        "t": t,
    }


def _dataset(t, s, fields, scalars, ints, attrs, pos, vel, z, nhist, H, acc, k_end, t_end, prev):
    data = {}
    for i, (name, (long_name, units)) in enumerate(_FIELDS.items()):
        data[name] = (("t", "s"), fields[:, i, :], {"long_name": long_name, "units": units})
    for i, (name, (long_name, units)) in enumerate(_SCALARS.items()):
        data[name] = (("t",), scalars[:, i], {"long_name": long_name, "units": units})
    for i, (name, (long_name, units)) in enumerate(_INTS.items()):
        data[name] = (("t",), ints[:, i], {"long_name": long_name, "units": units})
    state = {"long_name": "solver state for restart=", "units": "1"}
    data["restart_position"] = (("history", "component", "s"), pos, state)
    data["restart_velocity"] = (("history", "component", "s"), vel, state)
    data["restart_unknowns"] = (("zhistory", "unknown"), z, state)
    data["restart_inverse_jacobian"] = (("unknown", "unknown_"), H, state)
    data["restart_levels"] = (("level",), nhist, state)
    data["restart_accumulators"] = (("accumulator",), acc, state)
    coords = {
        "t": ("t", t, {"long_name": "time", "units": "heave periods"}),
        "s": ("s", s, {"long_name": "arclength from the leading edge", "units": "1"}),
    }
    history = f"{datetime.now(timezone.utc).isoformat(timespec='seconds')} foilsweep.simulate"
    if prev is not None:
        history = prev["attrs"].get("history", "") + "\n" + history + " (restart)"
    attrs = dict(attrs)
    attrs.update(
        title="Heaved elastic foil in anisotropic Coulomb friction",
        source=f"foilsweep {__version__}",
        foilsweep_version=__version__,
        history=history,
        references=REFERENCE,
        restart_step=int(k_end),
        restart_t=float(t_end),
        t_origin=float(prev["attrs"].get("t_origin", 0.0)) if prev is not None else 0.0,
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)
