"""Synthetic trajectory Datasets shaped like docs/trajectory.md, built from signals whose answers are known."""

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
        data["x_t"] = (("t", "s"), np.asarray(x_t, dtype=float), {"long_name": "horizontal velocity", "units": "1"})
    if y_t is not None:
        data["y_t"] = (("t", "s"), np.asarray(y_t, dtype=float), {"long_name": "vertical velocity", "units": "1"})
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
