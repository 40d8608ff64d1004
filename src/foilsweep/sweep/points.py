"""One sweep point as a dask task: simulate, reduce, and turn any failure into a recorded status."""

from __future__ import annotations

import json
import math
import time
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from ..errors import ConvergenceError
from ..parameters import MIN_N, declared
from ..restart import RestartState
from .cube import CONVERGED, FAILED
from .grid import Point

__all__ = [
    "PointFunction",
    "decode_state",
    "encode_state",
    "floquet_values",
    "run_link",
    "run_single",
    "settle_options",
    "simulate_arguments",
    "simulate_point",
    "warm_up",
]

#: ``point_function(parameters, config, restart) -> (values, state)``: ``parameters`` holds A, B, mu_t,
#: mu_f; ``restart`` is the previous point's state in a continuation branch (None otherwise); ``values``
#: maps cube variable names to values; ``state`` is what the next point of the branch starts from.
PointFunction = Callable[[dict, dict, Any], tuple[dict, Any]]


class ReductionError(RuntimeError):
    """The trajectory was computed but reducing it to the cube's variables failed."""


#: turning over one grid interval (rad, the cube's ``max_turning``) beyond which a converged point is
#: recorded as failed: the discrete curve then folds back within one interval, so no value computed from it
#: means anything (the paper gallery of da3acde held two such "converged" points in resonance_A, at mu =
#: 0.1 and A = 0.5, B = 0.136 and A = 0.07, B = 0.0058: max_turning 6e30 and 3e37, mean powers 5e91 and
#: -4e109). Resolved states turn 0.01-0.06 rad; the under-resolved ones that still carry a trend, 0.2-2
#: (docs/sweeps.md, "Is a point resolved?").
UNREPRESENTABLE_TURNING = math.pi


def _initial_state(config: dict, A: float, B: float, n: int) -> dict:
    if config["initial"] == "rest":
        return {}
    from foilsweep import linear

    s = np.arange(n + 1) / n
    if config["initial"] == "paper":
        kappa0, kappa_t0 = linear.paper_initial_curvature(A, s)
    else:
        kappa0, kappa_t0 = linear.periodic_initial_curvature(A, B, s)
    return {"kappa0": kappa0, "kappa_t0": kappa_t0}


def encode_state(state) -> str:
    """A continuation state as text for the cube's ``restart_state`` variable: a :class:`RestartState` (or
    the Dataset it wraps) as :meth:`RestartState.encode` writes it, anything else (a stand-in point
    function's state) as JSON; "" for None."""
    if state is None:
        return ""
    if isinstance(state, RestartState):
        return state.encode()
    if isinstance(state, xr.Dataset):
        return RestartState(state).encode()
    return "json:" + json.dumps(state)


def decode_state(text: str):
    """Inverse of :func:`encode_state`: a :class:`RestartState` (or a stand-in's JSON state, or None)."""
    if not text:
        return None
    if text.startswith("json:"):
        return json.loads(text[5:])
    return RestartState.decode(text)


def simulate_arguments(config: dict, values: dict, restart: bool = False) -> dict:
    """The keyword arguments of :func:`foilsweep.simulate` for one point of a (normalised) sweep config:
    ``values`` holds the point's grid parameters (A, B, mu_t, mu_f, ...), the config its top-level ones
    (base, periods) and ``numerics``. Keys the config does not give are left to simulate's defaults; with
    ``restart`` the ones a restart fixes (base, n, steps_per_period) are left out, since they come with the
    state."""
    out = {}
    for p in declared():
        if restart and p.on_restart == "match":
            continue
        where = values if p.where == "grid" else config if p.where == "top" else config.get("numerics", {})
        if p.name in where:
            out[p.name] = where[p.name]
    return out


def simulate_point(parameters: dict, config: dict, restart: RestartState | None = None):
    """The real point function: :func:`foilsweep.simulate` for ``config["periods"]``, then the reduction.

    A continuation step passes the previous point's state as ``restart`` (then ``initial`` is not used).
    Returns ``(values, state)`` with ``state`` the :class:`RestartState` the trajectory ends in.
    """
    from foilsweep.simulate import simulate

    from .reduce import reduce_trajectory

    kwargs = simulate_arguments(config, parameters, restart=restart is not None)
    if restart is None:
        kwargs.update(_initial_state(config, parameters["A"], parameters["B"], config["numerics"]["n"]))
    ds = simulate(**kwargs, restart=restart, settle=settle_options(config))
    try:
        values = reduce_trajectory(ds, config)
    except Exception as exc:  # noqa: BLE001 - say which half failed: the solver converged
        raise ReductionError(
            f"the simulation converged but its reduction failed: {_failure_message(exc)}"
        ) from exc
    turning = float(values.get("max_turning", math.nan))
    if turning > UNREPRESENTABLE_TURNING:
        raise ReductionError(
            f"the simulation converged to a state its grid cannot represent: it turns {turning:.3g} rad over "
            f"one of its n = {config['numerics']['n']} intervals in the analysed window (more than pi, so "
            "the curve folds back within an interval); its values would be meaningless"
        )
    dynamics = config.get("dynamics", {})
    if dynamics.get("floquet"):
        values.update(floquet_values(ds, config, int(values["period"])))
    elif dynamics.get("lyapunov"):
        values.update(lyapunov_values(ds, config))
    # the state the point's own run ends in: a continuation goes on from there, dynamics or not
    return values, RestartState.of(ds)


def lyapunov_values(ds, config: dict) -> dict:
    """``lyapunov`` and ``lyapunov_error`` of a point from the final state of its trajectory ``ds``
    (foilsweep.dynamics.lyapunov with ``transient=0`` over ``dynamics.lyapunov_periods``, its own tight
    solver tolerance, the point's numerics otherwise); NaN when the twin run does not converge."""
    from foilsweep.dynamics import lyapunov

    periods = int(config["dynamics"]["lyapunov_periods"])
    try:
        result = lyapunov(restart=ds, transient=0, periods=periods, blocks=min(5, periods))
    except ConvergenceError:
        return {"lyapunov": np.nan, "lyapunov_error": np.nan}
    return {"lyapunov": np.float64(result.lyapunov), "lyapunov_error": np.float64(result.lyapunov_error)}


def floquet_values(ds, config: dict, period: int) -> dict:
    """The cube's ``dynamics``, ``rotation_number``, ``rotation_error``, ``floquet_*`` and ``lyapunov*``
    values of a point from its trajectory ``ds`` and its ``period`` over the window:
    foilsweep.dynamics.characterise (Floquet multipliers of a periodic state; lambda_1, the class and the
    rotation number of the others; lambda_1 of periodic states too with ``dynamics.lyapunov``). Values a
    state does not have are NaN (kind ``undefined``)."""
    from foilsweep.dynamics import DYNAMICS_CLASSES, FLOQUET_KINDS, characterise

    dynamics = config["dynamics"]
    summary = characterise(
        ds,
        period=period,
        window=int(config["window"]),
        lyapunov_periods=int(dynamics["lyapunov_periods"]),
        with_lyapunov=bool(dynamics["lyapunov"]),
    )
    lyap, fl, rot = summary.lyapunov, summary.floquet, summary.rotation
    return {
        "dynamics": np.int8(DYNAMICS_CLASSES.index(summary.dynamics)),
        "rotation_number": np.float64(rot.rotation_number),
        "rotation_error": np.float64(rot.error),
        "floquet_modulus": np.float64(fl.modulus if fl else np.nan),
        "floquet_kind": np.int8(FLOQUET_KINDS.index(fl.kind) if fl else 0),
        "floquet_angle": np.float64(fl.angle if fl else np.nan),
        "lyapunov": np.float64(lyap.lyapunov if lyap else np.nan),
        "lyapunov_error": np.float64(lyap.lyapunov_error if lyap else np.nan),
    }


def settle_options(config: dict) -> dict | None:
    """``simulate(settle=...)`` for a sweep point: the config's ``settle`` tolerances judged over its window
    and periodicity test. Without ``settle`` the criterion only monitors (the point runs all of ``periods``
    and the cube still says whether it had settled and how fast it contracted); None for a one-period
    window, which cannot be judged."""
    window = int(config["window"])
    if window < 2:
        return None
    given = config.get("settle")
    return dict(
        given or {},
        window=window,
        max_period=config["periodicity"]["max_period"],
        class_rtol=config["periodicity"]["rtol"],
        stop=given is not None,
    )


def warm_up(config: dict) -> float:
    """Compile (or load) the numba kernels once in this process before workers start; returns seconds.

    Several processes compiling the same ``cache=True`` functions at once can corrupt the cache
    (numba #4807), so the sweep runs one tiny simulation of the config's base here first.
    """
    from foilsweep.simulate import simulate

    start = time.perf_counter()
    simulate(**simulate_arguments({**config, **_WARM_UP}, _WARM_UP_POINT))
    return time.perf_counter() - start


#: the tiny run that warms the kernels up: a quarter period at the smallest n, the config's other keys kept
_WARM_UP = {"periods": 0.25, "numerics": {"n": MIN_N, "steps_per_period": 16, "save_every": 1}}
_WARM_UP_POINT = {"A": 0.05, "B": 1.0, "mu_t": 1.0, "mu_f": 0.5}


def _failure_message(exc: BaseException) -> str:
    if isinstance(exc, ConvergenceError):
        text = str(exc)
        if f"step {exc.step}" in text or f"step={exc.step}" in text:  # already says where
            return f"ConvergenceError: {text}"
        return f"ConvergenceError: {text} (t={exc.t:.6g}, step={exc.step}, residual={exc.residual:.3g})"
    if isinstance(exc, (ValueError, ArithmeticError, ReductionError)):
        return f"{type(exc).__name__}: {exc}"
    # Anything else is most likely a bug: keep where it happened.
    where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    place = f" at {where.filename}:{where.lineno}" if where else ""
    return f"{type(exc).__name__}: {exc}{place}"


def _run(point_function: PointFunction, point: Point, config: dict, restart) -> tuple[dict, Any]:
    start = time.perf_counter()
    cpu_start = time.thread_time()  # the point computes in this thread (the kernel only drops the GIL)
    try:
        values, state = point_function(point.parameters, config, restart)
        record = {"status": CONVERGED, "message": "", "values": dict(values)}
    except Exception as exc:  # noqa: BLE001 - a failed point is recorded, the sweep goes on
        record = {"status": FAILED, "message": _failure_message(exc), "values": {}}
        state = None
    record["index"] = point.index
    record["label"] = point.label()
    record["values"]["message"] = record["message"]
    record["values"]["wall_time"] = record["seconds"] = time.perf_counter() - start
    record["values"]["cpu_time"] = record["cpu_seconds"] = time.thread_time() - cpu_start
    return record, state


def run_single(point_function: PointFunction, point: Point, config: dict, writer=None) -> dict:
    """Run one independent point; returns its record (index, label, status, message, values).

    With a ``writer`` (a :class:`~foilsweep.sweep.cube.CubeWriter`) the point is written into the cube
    here, by the worker, and the record comes back without its values.
    """
    record = _run(point_function, point, config, None)[0]
    return writer.write_record(record) if writer is not None else record


def run_link(
    point_function: PointFunction, point: Point, config: dict, carried, writer=None
) -> tuple[dict, Any]:
    """Run one continuation step from ``carried`` (the last converged state of the branch, or None).

    Returns the record and the state the next step starts from: this point's final state if it
    converged, else ``carried`` unchanged (the branch continues from its last converged point). With a
    ``writer`` the point is written here (as in :func:`run_single`).
    """
    record, state = _run(point_function, point, config, carried)
    if record["status"] == CONVERGED:
        # Stored with the point, so a resumed branch starts here instead of re-running its beginning.
        record["values"]["restart_state"] = encode_state(state)
    else:
        state = carried
    return (writer.write_record(record) if writer is not None else record), state
