"""Reductions of the leading-edge cubes (issue 12): speed, power and efficiency of clamped, pinned and
pitching edges, the pinned boundary layer and the pinned resonances, for the figures and fits beyond the
paper.

The efficiency is the swimming speed per unit input power, -ū / P̄ (body lengths per heave period per unit
of nondimensional power). The pinned boundary-layer prediction these reductions test is derived in
``docs/leading_edge.md``: the pin removes the clamp's slope mismatch and leaves a curvature mismatch, so the
layer keeps the width (B / mu_t)^(1/3) but its heave force is, at leading order, in quadrature with the heave
velocity and does no mean work.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from foilsweep import linear

from .cubes import converged, flag_mask, only, values
from .derived import collapse_spread, log_peaks, nearest_peak, powerlaw_fit, x_derivatives

__all__ = [
    "PINNED_LAYER_EXPONENTS",
    "SWIMMING",
    "efficiency",
    "not_settled",
    "edge_scaling_fits",
    "local_slopes",
    "pinned_layer_profiles",
    "pinned_layer_fits",
    "pitch_summary",
    "pinned_resonance_peaks",
]

#: below this -ū (body lengths per heave period) a point is not swimming: the pinned foil at mu_t <~ 1 turns
#: to lie along the heave and slides up and down (-ū ~ 1e-11); such points are left out of log-log fits
SWIMMING = 1e-6

#: the pinned layer's predicted scalings when the outer wave no longer changes with mu_t
#: (docs/leading_edge.md): width x ~ mu_t^(-1/3), curvature O(1), |y_xxx(0)| ~ mu_t^(1/3), |y_xxxx| at
#: the edge ~ mu_t^(2/3)
PINNED_LAYER_EXPONENTS = {"width": -1.0 / 3.0, "third": 1.0 / 3.0, "fourth": 2.0 / 3.0}


def efficiency(cube: xr.Dataset) -> xr.DataArray:
    """-ū / P̄ of every converged point with P̄ > 0 (NaN elsewhere): swimming speed per unit input power."""
    speed = cube["speed"]
    power = cube["mean_power"]
    ok = converged(cube) & (power > 0)
    out = (speed / power).where(ok)
    out.attrs = {
        "long_name": "locomotor efficiency -u / P (speed per unit mean input power)",
        "units": "1",
    }
    return out


def not_settled(cube: xr.Dataset) -> xr.DataArray:
    """Points the settle criterion judged and found still drifting at the cap (all False for a cube
    without the ``settled`` flag, e.g. a fixed-length run): the figures draw them as open markers."""
    if "settled" not in cube:
        return xr.zeros_like(cube["status"], dtype=bool)
    return flag_mask(cube["settled"], "not_settled", "settled")


def edge_scaling_fits(cube: xr.Dataset, mu_t_min: float = 100.0, mu_t_max: float = math.inf) -> dict:
    """Power-law exponents of -ū, P̄ and -ū / P̄ against mu_t for each B over [mu_t_min, mu_t_max]:
    {B: {"speed": fit, "power": fit, "efficiency": fit}} (fits of :func:`derived.powerlaw_fit`, with their
    95 % intervals; converged, swimming points only: -ū > :data:`SWIMMING`)."""
    cube = only(cube, keep=("B", "mu_t"))
    eff = efficiency(cube)
    out = {}
    for b in values(cube, "B"):
        part = cube.sel(B=b)
        mu_t = values(part, "mu_t")
        ok = converged(part).values & (mu_t >= mu_t_min * (1 - 1e-9)) & (mu_t <= mu_t_max * (1 + 1e-9))
        speed = part["speed"].values
        ok &= speed > SWIMMING
        out[float(b)] = {
            "speed": powerlaw_fit(mu_t[ok], speed[ok]),
            "power": powerlaw_fit(mu_t[ok], part["mean_power"].values[ok]),
            "efficiency": powerlaw_fit(mu_t[ok], eff.sel(B=b).values[ok]),
        }
    return out


def local_slopes(mu_t, y) -> tuple[np.ndarray, np.ndarray]:
    """d log y / d log mu_t between neighbouring points (positive finite pairs), at their geometric
    midpoints."""
    mu_t = np.asarray(mu_t, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y) & (y > 0) & (mu_t > 0)
    m, v = np.log(mu_t[ok]), np.log(y[ok])
    if m.size < 2:
        return np.array([]), np.array([])
    return np.exp(0.5 * (m[1:] + m[:-1])), np.diff(v) / np.diff(m)


def pinned_layer_profiles(cube: xr.Dataset) -> list[dict]:
    """For each mu_t of a cube with stored shapes: the envelope over the stored phases of |y_x|, |y_xx|,
    |y_xxx| and |y_xxxx| against x - X0 (the time-mean distance from the leading edge), from the shapes at
    the arclength nodes (``analysis.shape_derivatives``). A time-independent profile: the pinned layer's
    forcing turns with the phase, so no one snapshot shows it whole. Points whose body turns vertical
    somewhere are left out."""
    cube = only(cube, keep=("mu_t",))
    ok = converged(cube)
    s = values(cube, "s")
    out = []
    for mu_t in values(cube, "mu_t"):
        if not bool(ok.sel(mu_t=mu_t)):
            continue
        point = cube.sel(mu_t=mu_t)
        sx = np.asarray(point["shape_x"].values, dtype=float)
        sy = np.asarray(point["shape_y"].values, dtype=float)
        try:
            d = [x_derivatives(s, sx[k], sy[k]) for k in range(sx.shape[0])]
        except ValueError:
            continue
        x = np.mean(sx - sx[:, :1], axis=0)
        out.append(
            dict(
                mu_t=float(mu_t),
                B=float(point["B"].values),
                x=x,
                **{
                    name: np.max([np.abs(e[order]) for e in d], axis=0)
                    for order, name in enumerate(("slope", "curvature", "third", "fourth"), start=1)
                },
            )
        )
    return out


def _width(profile: dict, reach: float = 0.5, x_max: float = 0.5) -> float:
    """Distance from the edge at which the curvature envelope first reaches ``reach`` of its largest value
    on [0, x_max]: the layer's width (linear interpolation between nodes)."""
    x, k = profile["x"], profile["curvature"]
    inside = x <= x_max
    target = reach * np.max(k[inside])
    above = np.nonzero(inside & (k >= target))[0]
    if above.size == 0 or above[0] == 0:
        return float("nan")
    j = above[0]
    return float(np.interp(target, [k[j - 1], k[j]], [x[j - 1], x[j]]))


def _layer_numbers(profiles: list[dict], xi_max: float) -> dict:
    mu_t = np.array([p["mu_t"] for p in profiles])
    width = np.array([_width(p) for p in profiles])
    third = np.array([p["third"][0] for p in profiles])
    fourth = np.array([p["fourth"][0] for p in profiles])
    curvature = np.array([np.max(p["curvature"][p["x"] <= 0.5]) for p in profiles])
    scaled = [
        (p["x"] * p["mu_t"] ** (1 / 3), p["curvature"] / c) for p, c in zip(profiles, curvature, strict=True)
    ]
    raw = [(p["x"], p["curvature"] / c) for p, c in zip(profiles, curvature, strict=True)]
    x_top = xi_max / mu_t.min() ** (1 / 3) if profiles else 1.0
    return {
        "mu_t": mu_t.tolist(),
        "width": width.tolist(),
        "width_exponent": powerlaw_fit(mu_t, width),
        "third_exponent": powerlaw_fit(mu_t, third),
        "fourth_exponent": powerlaw_fit(mu_t, fourth),
        "curvature_exponent": powerlaw_fit(mu_t, curvature),
        "collapse_scaled": collapse_spread(scaled, xi_max),
        "collapse_raw": collapse_spread(raw, x_top),
        "xi_max": float(xi_max),
    }


def pinned_layer_fits(profiles: list[dict], xi_max: float = 2.0, thin: float = 0.1) -> dict:
    """The pinned layer's numbers against mu_t: exponents of its width (:func:`_width`), of |y_xxx| and
    |y_xxxx| at the edge and of the largest curvature on [0, 0.5], each with its 95 % interval; and the
    collapse spread (``derived.collapse_spread``, 0 = perfect) of the curvature envelope scaled by its
    largest value against x mu_t^(1/3) (the predicted layer coordinate) beside the same against x (no
    rescaling), on xi in [0, xi_max].

    The same numbers under ``"thin"`` for the profiles whose predicted layer (B / mu_t)^(1/3) is at most
    ``thin`` of the body, where the derivation applies (a layer thin against the outer wave's curvature
    scale; docs/leading_edge.md), when at least two are; else ``"thin"`` is None. The whole range is
    always reported beside it."""
    out = _layer_numbers(profiles, xi_max)
    inside = [p for p in profiles if (p["B"] / p["mu_t"]) ** (1 / 3) <= thin * (1 + 1e-9)]
    out["thin"] = _layer_numbers(inside, xi_max) if len(inside) >= 2 else None
    out["thin_limit"] = float(thin)
    return out


def pitch_summary(cube: xr.Dataset) -> dict:
    """The pitch map reduced, per mu_t: the most efficient (pitch, pitch_phase) with its -ū, P̄ and -ū / P̄,
    the same at pitch = 0 (the paper's clamp), and the ratio; then, over the two extreme mu_t, the power's
    exponent log(P̄₂ / P̄₁) / log(mu_t₂ / mu_t₁) at the best point of the larger mu_t and at pitch = 0.
    The phases -π and π are the same motion: the largest relative difference of -ū between them is
    returned as ``wrap_mismatch`` (a check of the map, not physics)."""
    cube = only(cube, keep=("mu_t", "pitch", "pitch_phase"))
    eff = efficiency(cube)
    out: dict = {"by_mu_t": {}}
    mu_ts = values(cube, "mu_t")
    for m in mu_ts:
        e = eff.sel(mu_t=m)
        part = cube.sel(mu_t=m)
        if not np.isfinite(e.values).any():
            out["by_mu_t"][float(m)] = None
            continue
        i, j = np.unravel_index(np.nanargmax(e.transpose("pitch", "pitch_phase").values), e.shape)
        best = part.isel(pitch=i, pitch_phase=j)
        zero = part.sel(pitch=0.0, method="nearest").isel(pitch_phase=0)
        entry = {
            "pitch": float(best["pitch"]),
            "pitch_phase": float(best["pitch_phase"]),
            "speed": float(best["speed"]),
            "power": float(best["mean_power"]),
            "efficiency": float(best["speed"] / best["mean_power"]),
            "zero_speed": float(zero["speed"]),
            "zero_power": float(zero["mean_power"]),
            "zero_efficiency": float(zero["speed"] / zero["mean_power"]),
        }
        entry["gain"] = entry["efficiency"] / entry["zero_efficiency"]
        out["by_mu_t"][float(m)] = entry
    phases = values(cube, "pitch_phase")
    if phases.size > 1 and math.isclose(phases[-1] - phases[0], 2 * math.pi, rel_tol=1e-9):
        a, b = cube["speed"].isel(pitch_phase=0), cube["speed"].isel(pitch_phase=-1)
        ok = (converged(cube).isel(pitch_phase=0) & converged(cube).isel(pitch_phase=-1)).values
        scale = np.maximum(np.abs(a.values), 1e-12)
        out["wrap_mismatch"] = (
            float(np.max(np.abs(a.values - b.values)[ok] / scale[ok])) if ok.any() else math.nan
        )
    if mu_ts.size >= 2 and all(out["by_mu_t"].get(float(m)) for m in (mu_ts[0], mu_ts[-1])):
        lo, hi = out["by_mu_t"][float(mu_ts[0])], out["by_mu_t"][float(mu_ts[-1])]
        ratio = math.log(mu_ts[-1] / mu_ts[0])
        at_best = cube.sel(pitch=hi["pitch"], pitch_phase=hi["pitch_phase"])["mean_power"].values
        out["power_exponent_best"] = float(math.log(at_best[-1] / at_best[0]) / ratio)
        out["power_exponent_zero"] = float(math.log(hi["zero_power"] / lo["zero_power"]) / ratio)
        out["speed_exponent_zero"] = float(math.log(hi["zero_speed"] / lo["zero_speed"]) / ratio)
        speed_best = cube.sel(pitch=hi["pitch"], pitch_phase=hi["pitch_phase"])["speed"].values
        out["speed_exponent_best"] = float(math.log(speed_best[-1] / speed_best[0]) / ratio)
    return out


def pinned_resonance_peaks(cube: xr.Dataset, modes: int = 3, heave_tolerance: float = 0.01) -> dict:
    """Resonance peaks of A_v / A against B for each A of a fixed-base pinned cube, each matched to the
    nearest linear pinned resonance B_i = 4π² / beta_i^4 (tan beta = tanh beta) within a factor 2.5:
    {A: [{"mode", "B_linear", "B", "amplitude_ratio", "shift"} ...]} with shift = B / B_i - 1 (None where no
    peak is near B_i), and under ``"with_heave"`` the fraction of each A's converged points whose free end
    moves with the heave, |A_v / A - 1| < ``heave_tolerance``: the pinned foil turned to lie along the heave
    (or near it) and slides up and down instead of bending, so it shows no resonance."""
    cube = only(cube, keep=("A", "B"))
    linear_B = linear.pinned_resonant_B(modes)
    out: dict = {"with_heave": {}}
    for a in values(cube, "A"):
        part = cube.sel(A=a)
        B = values(part, "B")
        amp = np.where(converged(part).values, part["amplitude"].values, np.nan) / a
        finite = np.isfinite(amp)
        out["with_heave"][float(a)] = (
            float(np.mean(np.abs(amp[finite] - 1.0) < heave_tolerance)) if finite.any() else math.nan
        )
        peaks = [p for p in log_peaks(B, amp) if not p["edge"]]
        rows = []
        for i, b in enumerate(linear_B, start=1):
            if not B.min() <= b <= B.max():
                continue
            p = nearest_peak(peaks, b)
            rows.append(
                dict(
                    mode=i,
                    B_linear=float(b),
                    B=None if p is None else p["B"],
                    amplitude_ratio=None if p is None else p["amplitude"],
                    shift=None if p is None else p["B"] / b - 1.0,
                )
            )
        out[float(a)] = rows
    return out
