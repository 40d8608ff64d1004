"""What a sweep will cost: seconds per time step from measured costs, per base, heave, friction and n.

The table (``cost_table.json`` beside this module) is written by ``benchmarks/cost_table.py`` from the
points of finished paper-resolution cubes, binned by base, A and mu_t (nearest bin in log mu_t and A) at
n = 64; other n scale as a mix of the residual work (linear in n) and the quasi-Newton updates
(quadratic), the split measured by ``benchmarks/kernel.py --scaling``. It gives two numbers per point:

- ``cap``, an upper bound: every point runs all of ``periods`` at the median cost per step of the
  converged points of its cell (``cells``: wall time / (periods_run * steps_per_period));
- ``expected``: the mean cost per *capped* step of every point of its cell, converged or failed
  (``expected_cells``: wall time / (periods * steps_per_period)), kept apart for sweeps with and without
  ``settle``. A settled stop, a failure that ends a point early and the heavy iterations of the whipping
  regime all depend on the state, which no plan knows; averaging what the measured cubes' points cost
  per step of their cap prices them as they happened there. The mean, not the median: the total is a sum,
  and the costly tail (points near resonance, the whipping regime) is where medians fell short
  (resonance_A: 1568 core-s predicted by medians of converged points, 4940 measured).

Sweeps that ask for ``dynamics`` (Floquet multipliers, Lyapunov exponents: twin runs beyond the
trajectory) are left out of the cells and priced with ``dynamics_factor``, the ratio of their measured
cost to what the cells expect of the same points. A cell the table lacks falls back to the cap times
``settle_fraction`` (the fraction of capped periods the settled cubes ran), and a base it lacks to the old
prototype's 45 us per step.
"""

from __future__ import annotations

import json
import math
from functools import cache
from importlib import resources

import numpy as np

__all__ = [
    "PointCost",
    "cost_table",
    "estimate_counts",
    "estimate_points",
    "expected_seconds_per_capped_step",
    "seconds_per_step",
    "sweep_kind",
]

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


def sweep_kind(config: dict) -> str:
    """``settle`` or ``fixed_length``: which expected cells price the sweep."""
    return "settle" if config.get("settle") is not None else "fixed_length"


def _cell(table: dict, cells, A: float, mu_t: float):
    A_bins = np.asarray(table["A_bins"], dtype=float)
    mu_bins = np.asarray(table["mu_t_bins"], dtype=float)
    i = int(np.argmin(np.abs(A_bins - A)))
    j = int(np.argmin(np.abs(np.log10(mu_bins) - math.log10(max(mu_t, 1e-3)))))
    value = cells[i][j]
    return None if value is None or not math.isfinite(value) else float(value)


def seconds_per_step(base: str, A: float, mu_t: float, n: int, table: dict | None = None) -> float:
    """Measured seconds per time step of a point (nearest cell of the table), scaled to ``n``."""
    table = cost_table() if table is None else table
    cells = table.get("cells", {}).get(base)
    if not cells:
        return FALLBACK_SECONDS_PER_STEP_N64 * _n_factor(n)
    value = _cell(table, cells, A, mu_t)
    if value is None:  # an empty cell: the base's median
        finite = [v for row in cells for v in row if v is not None and math.isfinite(v)]
        value = float(np.median(finite))
    return value * _n_factor(n)


def expected_seconds_per_capped_step(
    base: str, kind: str, A: float, mu_t: float, n: int, table: dict | None = None
) -> float | None:
    """Mean seconds per capped step of the table's points of this cell (``kind``: see :func:`sweep_kind`),
    scaled to ``n``; None where the table has no such cell."""
    table = cost_table() if table is None else table
    cells = table.get("expected_cells", {}).get(f"{base}/{kind}")
    if not cells:
        return None
    value = _cell(table, cells, A, mu_t)
    return None if value is None else value * _n_factor(n)


class PointCost(dict):
    """``cap`` and ``expected`` single-core seconds, and ``basis`` (one sentence on how)."""


def estimate_points(config: dict, parameters: list[dict], table: dict | None = None) -> PointCost:
    """Single-core seconds of simulating these points under ``config`` (see the module docstring)."""
    counts: dict[tuple[float, float], int] = {}
    for p in parameters:
        key = (float(p["A"]), float(p["mu_t"]))
        counts[key] = counts.get(key, 0) + 1
    return estimate_counts(config, counts, table)


def estimate_counts(
    config: dict, counts: dict[tuple[float, float], int], table: dict | None = None
) -> PointCost:
    """As :func:`estimate_points`, from the number of points of each (A, mu_t): the cost depends on nothing
    else, so a grid of any size is priced from its axes. ``table``: another table than the shipped one
    (``benchmarks/cost_table.py`` prices each cube from a table made without it)."""
    table = cost_table() if table is None else table
    num = config["numerics"]
    base, kind, n = config["base"], sweep_kind(config), num["n"]
    steps = config["periods"] * num["steps_per_period"]
    fraction = 1.0
    if kind == "settle":
        fraction = float(table.get("settle_fraction", {}).get(base, 1.0))
    cap = expected = 0.0
    measured_cells = fallback = 0
    for (A, mu_t), count in counts.items():
        per_step = seconds_per_step(base, A, mu_t, n, table)
        cap += per_step * steps * count
        mean = expected_seconds_per_capped_step(base, kind, A, mu_t, n, table)
        if mean is None:
            expected += per_step * fraction * steps * count
            fallback += count
        else:
            expected += mean * steps * count
            measured_cells += count
    factor = 1.0
    if config.get("dynamics") is not None:
        factor = float(table.get("dynamics_factor", {}).get(base, 1.0))
        cap, expected = cap * factor, expected * factor
    if table.get("cells"):
        basis = (
            f"measured: {table.get('source', 'cost table')}; per-point cell of (A, mu_t) at n = 64, "
            f"scaled to n = {n}"
        )
        if measured_cells:
            basis += f"; expected from the mean cost per capped step of the cells' points ({kind})"
        if fallback and fraction < 1.0:
            basis += f"; settle: {fraction:.0%} of the cap expected where a cell has no such points"
        if factor != 1.0:
            basis += f"; dynamics: x{factor:.2f} (measured on the table's sweeps with dynamics)"
    else:
        basis = (
            f"model: {FALLBACK_SECONDS_PER_STEP_N64 * 1e6:.0f} us per step at n = 64 (no cost table shipped)"
        )
        if fraction < 1.0:
            basis += f"; settle: {fraction:.0%} of the cap expected"
    return PointCost(cap=cap, expected=expected, basis=basis)
