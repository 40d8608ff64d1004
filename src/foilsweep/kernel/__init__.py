"""Compiled numerics (numba, float64 arrays only): residual, friction integrals, Broyden, time loop.

Nothing here knows about xarray, configs or I/O; ``foilsweep.simulate`` is the public front.
"""

from ._cache import drop_stale_cache

# numba invalidates a cached function only when its own file changes, not when a compiled callee in
# another file does (numba #6845), so a stale cache could run old code: drop it when any source changed.
drop_stale_cache()

from ._broyden import NOT_FINITE, OK, STALLED, fd_inverse_jacobian, solve
from ._friction import unit_velocity_mean
from ._residual import N_PRM, N_ROWS, evaluate, shape
from ._stepper import initial_state, run

__all__ = [
    "OK",
    "STALLED",
    "NOT_FINITE",
    "N_PRM",
    "N_ROWS",
    "evaluate",
    "fd_inverse_jacobian",
    "initial_state",
    "run",
    "shape",
    "solve",
    "unit_velocity_mean",
]
