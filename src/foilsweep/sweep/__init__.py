"""Sweeps: a YAML config over (A, B, mu_t, mu_f) run point by point on dask into one resumable zarr cube.

The public names: :func:`load_config`, :func:`validate_config`, :func:`expand_grid`, :func:`run_sweep`,
:func:`plan_sweep` and :func:`open_cube` (also ``foilsweep.open_cube``); :class:`Executor` says where
the points run (local processes, a scheduler address, SLURM jobs). See docs/sweeps.md.
"""

from .config import (
    ConfigError,
    Grid,
    Point,
    expand_grid,
    load_config,
    normalize_config,
    schema,
    validate_config,
)
from .cube import describe_cube, open_cube
from .executor import Executor
from .run import (
    CubeDamagedError,
    CubeLockedError,
    FailedPointsError,
    SweepError,
    TooLargeError,
    plan_sweep,
    run_sweep,
)
from .verify import verify_cube

__all__ = [
    "ConfigError",
    "CubeDamagedError",
    "CubeLockedError",
    "Executor",
    "TooLargeError",
    "verify_cube",
    "FailedPointsError",
    "Grid",
    "Point",
    "SweepError",
    "describe_cube",
    "expand_grid",
    "load_config",
    "normalize_config",
    "open_cube",
    "plan_sweep",
    "run_sweep",
    "schema",
    "validate_config",
]
