"""Per-point reduction: one trajectory from simulate() to the cube's per-point variables (via analysis)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .cube import NOT_JUDGED, extra_coords

__all__ = ["fit_length", "reduce_trajectory"]


def fit_length(values, length: int) -> np.ndarray:
    """The last ``length`` entries of ``values`` as float64, padded with NaN in front if there are fewer."""
    values = np.asarray(values, dtype=float).ravel()
    if values.size >= length:
        return values[values.size - length :]
    return np.concatenate([np.full(length - values.size, np.nan), values])


def reduce_trajectory(ds: xr.Dataset, config: dict) -> dict[str, np.ndarray]:
    """Reduce one trajectory to the cube's per-point variables for a normalised sweep config.

    Every measure is taken over the trailing ``config["window"]`` periods of ``ds`` (for a continuation
    step, the periods of this step only). Uses :mod:`foilsweep.analysis`: ``periodicity``,
    ``vibration_amplitude``, ``spectrum``, ``mean_speed`` (free base only; ``speed = -u_bar``),
    ``mean_power``, ``trailing`` and ``free_end``.

    Returns
    -------
    dict
        Variable name -> value of the shape :func:`foilsweep.sweep.cube.cube_variables` gives it
        (everything but ``status``, ``message``, ``wall_time`` and ``cpu_time``, which the runner adds).
    """
    from foilsweep import analysis

    window = int(config["window"])
    store = config["store"]
    coords = extra_coords(config)
    out: dict[str, np.ndarray] = {}

    if window >= 2:
        per = analysis.periodicity(
            ds,
            periods=window,
            max_period=config["periodicity"]["max_period"],
            rtol=config["periodicity"]["rtol"],
        )
        out["period"] = np.int16(per.period)
        out["symmetric"] = np.bool_(per.symmetric)
        out["periodicity_mismatch"] = np.float64(per.mismatch)
    else:  # one period cannot be compared with the next: not tested (period 0, mismatch NaN)
        out["period"], out["symmetric"], out["periodicity_mismatch"] = np.int16(0), np.bool_(False), np.nan

    amp = analysis.vibration_amplitude(ds, periods=window)
    out["amplitude"] = np.float64(amp.amplitude)
    out["amplitude_positive"] = fit_length(amp.positive, window)
    out["amplitude_negative"] = fit_length(amp.negative, window)

    if config["base"] == "free":
        speed = analysis.mean_speed(ds, periods=window)
        out["speed"] = np.float64(-speed.value)
        out["speed_drift"] = np.float64(-speed.drift)
    else:
        out["speed"] = out["speed_drift"] = np.float64(np.nan)
    power = analysis.mean_power(ds, periods=window)
    out["mean_power"] = np.float64(power.value)
    out["power_drift"] = np.float64(power.drift)

    if store["spectrum"]:
        frequency, amplitude = analysis.spectrum(ds, periods=window)
        target = coords["frequency"][0]
        # Same resolution (1/window) by construction; interpolation only guards against an offset grid.
        out["spectrum"] = np.interp(
            target, np.asarray(frequency, float), np.asarray(amplitude, float), left=np.nan, right=np.nan
        )
    if store["shapes"]:
        t_end = float(ds["t"][-1])
        times = t_end - 1.0 + coords["phase"][0]
        last = ds[["x", "y"]].sel(t=times, method="nearest")
        out["shape_x"] = np.asarray(last["x"].values, dtype=float)
        out["shape_y"] = np.asarray(last["y"].values, dtype=float)
    if store["tip"]:
        tip = analysis.free_end(analysis.trailing(ds, window))
        samples = len(coords["sample"][0])
        out["tip_y"] = fit_length(tip["y"].values, samples)
        out["tip_y_t"] = fit_length(tip["y_t"].values, samples)

    # the resolution check: the largest angle the foil turns through over one interval of the grid
    kappa = analysis.trailing(ds, window)["kappa"]
    out["max_turning"] = np.float64(np.abs(kappa.values).max() / (kappa.sizes["s"] - 1))
    out["regularised_steps"] = np.int64(ds["regularised"].sum()) if "regularised" in ds else np.int64(-1)
    out["iterations"] = np.float64(ds["iterations"].mean()) if "iterations" in ds else np.float64(np.nan)
    out["t_end"] = np.float64(ds["t"][-1])
    out["periods_run"] = np.float64(ds.attrs.get("periods_run", ds.attrs.get("periods", np.nan)))
    out["settled"] = np.int8(ds.attrs.get("settled", NOT_JUDGED))
    out["contraction"] = np.float64(ds.attrs.get("contraction", np.nan))
    return out
