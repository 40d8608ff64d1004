"""One contract for the numerics that simulate and the sweep config validator share (n, save_every, ...)."""

from __future__ import annotations

import numbers

__all__ = ["MIN_N", "numerics_problems", "trajectory_bytes"]

#: the fewest arclength intervals the kernel accepts (its stencils need a few interior nodes)
MIN_N = 8


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def numerics_problems(
    n=None, steps_per_period=None, save_every=None, nsteps: int | None = None, prefix: str = ""
) -> list[tuple[str, str]]:
    """Every problem of a set of numerics as ``(argument, message)``; empty if they are valid.

    Arguments left None are not checked. ``nsteps`` (the run's length in steps), when known, bounds
    ``save_every``: a save interval longer than the run would keep only the initial state. ``prefix``
    goes before the names of other arguments a message mentions (the config says ``numerics.``).
    """
    out: list[tuple[str, str]] = []
    if n is not None and (not _is_int(n) or n < MIN_N):
        out.append(("n", f"must be an integer >= {MIN_N}, got {n!r}"))
    spp_ok = _is_int(steps_per_period) and steps_per_period >= 1
    if steps_per_period is not None and not spp_ok:
        out.append(("steps_per_period", f"must be an integer >= 1, got {steps_per_period!r}"))
    if save_every is None:
        return out
    if not _is_int(save_every) or save_every < 1:
        out.append(("save_every", f"must be an integer >= 1, got {save_every!r}"))
    elif spp_ok and steps_per_period % save_every:
        out.append(
            (
                "save_every",
                f"must divide {prefix}steps_per_period ({steps_per_period}) so that whole periods are saved, "
                f"got {save_every}",
            )
        )
    elif nsteps is not None and save_every > nsteps:
        out.append(
            (
                "save_every",
                f"({save_every}) exceeds the run's {nsteps} steps: nothing after t = 0 would be saved",
            )
        )
    return out


#: float64 values saved per node and per saved step (x, y, x_t, y_t, kappa, tension), and per saved step
_FIELDS, _SCALARS_AND_INTS = 6, 16


def trajectory_bytes(n: int, saved_steps: int, free: bool = True) -> int:
    """Bytes a trajectory of ``saved_steps`` saved steps at ``n`` intervals needs in memory: the saved
    arrays (allocated at once, and about as much again when reduced or copied) plus the solver's dense
    m x m matrices (inverse Jacobian, finite-difference Jacobian, LAPACK work)."""
    m = n + 1 if free else n
    saved = saved_steps * (_FIELDS * (n + 1) + _SCALARS_AND_INTS) * 8
    return int(2 * saved + 6 * m * m * 8)
