"""The numerics contract under its older name: ``MIN_N`` and ``numerics_problems`` now live in
:mod:`foilsweep.parameters` (the one declaration of every parameter), ``trajectory_bytes`` in
:mod:`foilsweep.resources`. Kept so that code importing them from here still works."""

from __future__ import annotations

from .parameters import MIN_N, numerics_problems
from .resources import trajectory_bytes

__all__ = ["MIN_N", "numerics_problems", "trajectory_bytes"]
