"""What a sweep will cost: seconds per time step from measured costs, per base, heave, friction and n.

The table (``cost_table.json`` beside this module) is written by ``benchmarks/cost_table.py`` from the
points of finished paper-resolution cubes: each converged point's wall time divided by the time steps it
took (``periods_run * steps_per_period``), the median per (base, A bin, mu_t bin) at n = 64. A point is
priced from the cell of its own A and mu_t (nearest bin in log mu_t and A); other n scale as a mix of the
residual work (linear in n) and the quasi-Newton updates (quadratic), the split measured by
``benchmarks/kernel.py --scaling``.

Settled stop makes a point's cost depend on its state, which no plan knows. The estimate therefore gives two
numbers: ``cap`` (every point runs all of ``periods``: an upper bound) and ``expected`` (the cap times the
fraction of periods that the table's settled cubes of the same base actually ran, ``settle_fraction``).
Without ``settle`` both are the same.
"""

from __future__ import annotations

import json
import math
from functools import cache
from importlib import resources

import numpy as np

__all__ = ["PointCost", "cost_table", "estimate_counts", "estimate_points", "seconds_per_step"]

#: share of a step's work linear in n (residual evaluations); the rest is quadratic (rank-one updates)
LINEAR_SHARE = 0.75
#: used when the table has no cell for a base (a package built without one): the old prototype figure
FALLBACK_SECONDS_PER_STEP_N64 = 45e-6


@cache
def cost_table() -> dict:
    """The measured table, or an empty one if the package ships none."""
    try:
        text = resources.files("foilsweep.sweep").joinpath("cost_table.json").read_text()
    except FileNotFoundError:
        return {}
    return json.loads(text)


def _n_factor(n: int) -> float:
    r = n / 64.0
    return LINEAR_SHARE * r + (1.0 - LINEAR_SHARE) * r * r


def seconds_per_step(base: str, A: float, mu_t: float, n: int) -> float:
    """Measured seconds per time step of a point (nearest cell of the table), scaled to ``n``."""
    cells = cost_table().get("cells", {}).get(base)
    if not cells:
        return FALLBACK_SECONDS_PER_STEP_N64 * _n_factor(n)
    A_bins = np.asarray(cost_table()["A_bins"], dtype=float)
    mu_bins = np.asarray(cost_table()["mu_t_bins"], dtype=float)
    i = int(np.argmin(np.abs(A_bins - A)))
    j = int(np.argmin(np.abs(np.log10(mu_bins) - math.log10(max(mu_t, 1e-3)))))
    value = cells[i][j]
    if value is None or not math.isfinite(value):  # an empty cell: the base's median
        finite = [v for row in cells for v in row if v is not None and math.isfinite(v)]
        value = float(np.median(finite))
    return float(value) * _n_factor(n)


class PointCost(dict):
    """``cap`` and ``expected`` single-core seconds, and ``basis`` (one sentence on how)."""


def estimate_points(config: dict, parameters: list[dict]) -> PointCost:
    """Single-core seconds of simulating these points under ``config`` (see the module docstring)."""
    counts: dict[tuple[float, float], int] = {}
    for p in parameters:
        key = (float(p["A"]), float(p["mu_t"]))
        counts[key] = counts.get(key, 0) + 1
    return estimate_counts(config, counts)


def estimate_counts(config: dict, counts: dict[tuple[float, float], int]) -> PointCost:
    """As :func:`estimate_points`, from the number of points of each (A, mu_t): the cost depends on nothing
    else, so a grid of any size is priced from its axes."""
    num = config["numerics"]
    steps = config["periods"] * num["steps_per_period"]
    cap = sum(
        seconds_per_step(config["base"], A, mu_t, num["n"]) * steps * count
        for (A, mu_t), count in counts.items()
    )
    table = cost_table()
    fraction = 1.0
    if config.get("settle") is not None:
        fraction = float(table.get("settle_fraction", {}).get(config["base"], 1.0))
    if table.get("cells"):
        basis = (
            f"measured: {table.get('source', 'cost table')}; per-point cell of (A, mu_t) at n = 64, "
            f"scaled to n = {num['n']}"
        )
    else:
        basis = (
            f"model: {FALLBACK_SECONDS_PER_STEP_N64 * 1e6:.0f} us per step at n = 64 (no cost table shipped)"
        )
    if fraction < 1.0:
        basis += f"; settle: {fraction:.0%} of the cap expected (measured on the table's settled cubes)"
    return PointCost(cap=cap, expected=cap * fraction, basis=basis)
