"""Stand-in point functions for tests and benchmarks only: known values, known cost, failures on demand.

Never used unless asked for by name (``run_sweep(..., point_function=...)`` or the CLI's hidden
``--point-function module:name``). Knobs come as keyword arguments (bind them with functools.partial) or,
for subprocess runs, from environment variables:

``FOILSWEEP_STANDIN_SECONDS``  seconds each point takes (default 0);
``FOILSWEEP_STANDIN_BUSY``      1: spend them computing (a CPU-bound point), else sleeping;
``FOILSWEEP_STANDIN_FAIL_B``    points with B above this value raise a ConvergenceError;
``FOILSWEEP_STANDIN_LOG``       a file to which every call appends one line (its parameters), so a test can
                                count how often each point was simulated.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import ConvergenceError
from .cube import TIMING, cube_variables, extra_coords

__all__ = ["crashing_point", "expected_amplitude", "synthetic_point"]


def expected_amplitude(A: float, B: float, mu_t: float, mu_f: float) -> float:
    """The ``amplitude`` the stand-in reports for a point (a smooth function of every parameter)."""
    return A * (1.0 + 1.0 / B) / (1.0 + mu_t) + 0.01 * mu_f


def _busy(seconds: float) -> None:
    end = time.perf_counter() + seconds
    x = 0.0
    while time.perf_counter() < end:
        for _ in range(2000):
            x = x * 0.999 + 1.0


def synthetic_point(
    parameters: dict,
    config: dict,
    restart=None,
    *,
    seconds: float | None = None,
    busy: bool | None = None,
    fail_B_above: float | None = None,
):
    """A point function with known results: every cube variable filled from a formula of the parameters.

    ``t_end`` counts the continuation steps taken so far in the branch times ``periods`` (so a test can
    see that state was carried) and the returned state is ``{"steps": k, "visited": [...]}``.
    """
    env = os.environ
    seconds = float(env.get("FOILSWEEP_STANDIN_SECONDS", 0.0)) if seconds is None else seconds
    busy = env.get("FOILSWEEP_STANDIN_BUSY", "0") == "1" if busy is None else busy
    if fail_B_above is None and env.get("FOILSWEEP_STANDIN_FAIL_B"):
        fail_B_above = float(env["FOILSWEEP_STANDIN_FAIL_B"])
    A, B, mu_t, mu_f = (float(parameters[k]) for k in ("A", "B", "mu_t", "mu_f"))
    if env.get("FOILSWEEP_STANDIN_LOG"):
        with open(env["FOILSWEEP_STANDIN_LOG"], "a", encoding="utf-8") as log:
            log.write(f"{A!r} {B!r} {mu_t!r} {mu_f!r}\n")
    if seconds > 0:
        (_busy if busy else time.sleep)(seconds)
    if fail_B_above is not None and B > fail_B_above:
        raise ConvergenceError(
            "stand-in failure on purpose", t=1.5, step=42, residual=3.0, parameters=dict(parameters)
        )
    steps = (restart or {}).get("steps", 0) + 1
    visited = [*(restart or {}).get("visited", []), B]
    amplitude = expected_amplitude(A, B, mu_t, mu_f)
    sizes = {d: len(v[0]) for d, v in extra_coords(config).items()}
    values = {}
    for name, spec in cube_variables(config).items():
        shape = tuple(sizes[d] for d in spec.dims)
        if spec.dtype == "object" or name == "status" or name in TIMING:
            continue
        if spec.dtype == "bool":
            values[name] = np.bool_(B > 1.0)
        elif spec.dtype.startswith("int"):
            values[name] = np.full(shape, 1 if B > 1.0 else 0, dtype=spec.dtype)
        else:
            ramp = np.arange(int(np.prod(shape)), dtype=float).reshape(shape) if shape else 0.0
            values[name] = amplitude * (1.0 + 0.001 * ramp) if shape else np.float64(amplitude)
    values["t_end"] = np.float64(steps * config["periods"])
    values["speed"] = np.float64(0.1 * A * mu_t**0.25) if config["base"] == "free" else np.float64(np.nan)
    return values, {"steps": steps, "visited": visited}


def crashing_point(parameters: dict, config: dict, restart=None):
    """Like :func:`synthetic_point`, but the worker process dies (``os._exit``) at B above 1."""
    if float(parameters["B"]) > 1.0:
        os._exit(3)
    return synthetic_point(parameters, config, restart)
