"""Synthetic trajectory Datasets shaped like docs/trajectory.md, from signals whose answers are known."""

from __future__ import annotations

import numpy as np
import xarray as xr


def times(periods: float, samples_per_period: int, t_start: float = 0.0) -> np.ndarray:
    count = int(round(periods * samples_per_period))
    return t_start + np.arange(count + 1) / samples_per_period


def make_trajectory(t, s, x, y, x_t=None, y_t=None, power=None, samples_per_period=None) -> xr.Dataset:
    """Wrap arrays x(t, s), y(t, s) (and velocities, power(t)) as a trajectory Dataset with its attributes."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    spp = samples_per_period or int(round(1 / (t[1] - t[0])))
    save_every = 2
    data = {
        "x": (("t", "s"), np.asarray(x, dtype=float), {"long_name": "horizontal position", "units": "1"}),
        "y": (("t", "s"), np.asarray(y, dtype=float), {"long_name": "vertical position", "units": "1"}),
    }
    if x_t is not None:
        data["x_t"] = (
            ("t", "s"),
            np.asarray(x_t, dtype=float),
            {"long_name": "horizontal velocity", "units": "1"},
        )
    if y_t is not None:
        data["y_t"] = (
            ("t", "s"),
            np.asarray(y_t, dtype=float),
            {"long_name": "vertical velocity", "units": "1"},
        )
    if power is not None:
        data["power"] = (("t",), np.asarray(power, dtype=float), {"long_name": "input power", "units": "1"})
    attrs = {
        "steps_per_period": spp * save_every,
        "save_every": save_every,
        "dt": 1.0 / (spp * save_every),
        "n": s.size - 1,
        "t_start": float(t[0]),
    }
    return xr.Dataset(data, coords={"t": t, "s": s}, attrs=attrs)


def free_end_trajectory(
    f, f_t, periods: float, samples_per_period: int = 50, n: int = 8, t_start: float = 0.0, A: float = 0.1
) -> xr.Dataset:
    """A fixed-base trajectory whose free end follows y = f(t) (velocity f_t(t)); body y blends linearly in s.

    The leading edge heaves as A sin 2πt; x = s (no locomotion).
    """
    t = times(periods, samples_per_period, t_start)
    s = np.linspace(0, 1, n + 1)
    heave = A * np.sin(2 * np.pi * t)
    heave_t = 2 * np.pi * A * np.cos(2 * np.pi * t)
    y = heave[:, None] * (1 - s) + f(t)[:, None] * s
    y_t = heave_t[:, None] * (1 - s) + f_t(t)[:, None] * s
    x = np.broadcast_to(s, y.shape).copy()
    return make_trajectory(t, s, x, y, np.zeros_like(x), y_t, samples_per_period=samples_per_period)


def sinusoids(components):
    """f(t) = sum a cos(2π nu t + phase) and f_t(t), from (a, nu, phase) triples (nu in heave frequencies)."""
    comps = [(float(a), float(nu), float(p)) for a, nu, p in components]

    def f(t):
        t = np.asarray(t, dtype=float)
        return sum(a * np.cos(2 * np.pi * nu * t + p) for a, nu, p in comps)

    def f_t(t):
        t = np.asarray(t, dtype=float)
        return sum(-2 * np.pi * nu * a * np.sin(2 * np.pi * nu * t + p) for a, nu, p in comps)

    return f, f_t


def locomoting_trajectory(
    X0, X0_t, wave, periods: float, samples_per_period: int = 50, n: int = 32, power=None, bend: float = 0.0
):
    """A free-base trajectory: leading edge at X0(t); x = X0 + s - bend s²; y = wave(t, xi) with xi = x - X0.

    Every node moves horizontally with the leading edge (x_t = X0_t), so the space-time mean of x_t is the
    mean of X0_t.
    """
    t = times(periods, samples_per_period)
    s = np.linspace(0, 1, n + 1)
    xi = s - bend * s**2
    x = X0(t)[:, None] + xi[None, :]
    x_t = np.broadcast_to(X0_t(t)[:, None], x.shape).copy()
    y = wave(t[:, None], xi[None, :])
    h = 1e-6
    y_t = (wave(t[:, None] + h, xi[None, :]) - wave(t[:, None] - h, xi[None, :])) / (2 * h)
    p = None if power is None else power(t)
    return make_trajectory(t, s, x, y, x_t, y_t, p, samples_per_period=samples_per_period)
