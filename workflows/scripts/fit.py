"""Fits of the workflow: turn cubes into the numbers the report compares with the paper's (one JSON each).

Usage: fit.py NAME key=CUBE ... --out results/fits/NAME.json [--options JSON]

Every quantity carries the paper's value and how it is compared (``within`` a tolerance, ``below`` or
``above`` it), so the report only has to print and mark. The values, tolerances and the paper's words come
from :mod:`foilsweep.analysis.paper`, the reductions of cubes from :mod:`foilsweep.analysis.cubes`; nothing
here draws. Nothing here is tuned to reach the paper's numbers.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

import foilsweep
from foilsweep import linear
from foilsweep.analysis import dynamics, edges, paper
from foilsweep.analysis.cubes import (
    boundary_layer_curves,
    boundary_layer_fits,
    branch_names,
    by_branch,
    converged,
    fmt,
    linear_solution,
    only,
    point_state,
    scaling_fits,
    state_label,
    tip_series,
    values,
)
from foilsweep.analysis.derived import log_peaks, nearest_peak


def quantity(
    key, label, value, paper=None, check=None, tolerance=None, interval=None, paper_text=None, note=None
) -> dict:
    """One fitted number with the paper's value and the comparison that decides pass / differs."""
    value = float(value) if value is not None else float("nan")
    return dict(
        key=key,
        label=label,
        value=value,
        interval=interval,
        paper=paper,
        check=check,
        tolerance=tolerance,
        paper_text=paper_text,
        note=note,
    )


def fit_lincomp(cube, options) -> list[dict]:
    run = tip_series(cube)[0]
    exact = linear_solution(run["A"], run["B"], run["initial"]).tip(run["t"])
    error = float(np.max(np.abs(run["y"] - exact)) / np.max(np.abs(exact)))
    return [
        quantity(
            "lincomp.max_error",
            "max |y(1,t) - y_linear(1,t)| / max |y_linear| over the run",
            error,
            **paper.LINCOMP_ERROR.comparison(),
        )
    ]


def fit_periodorbit(cube, options) -> list[dict]:
    """How many of fig:periodorbit's ten B reach the state the paper reports there."""
    cube = only(cube, keep=("B",))
    ok = converged(cube)
    matches, compared, listing = 0, 0, []
    states = paper.ORBIT_STATES
    for b in values(cube, "B"):
        theirs = states.get(min(states, key=lambda v: abs(v - b)))
        if theirs is None or not bool(ok.sel(B=b)):
            listing.append(f"B={fmt(b)}: failed")
            continue
        ours = point_state(cube.sel(B=b))
        compared += 1
        matches += int(state_label(*ours) == state_label(*theirs))
        listing.append(f"B={fmt(b)}: {state_label(*ours)} (paper {state_label(*theirs)})")
    return [
        quantity(
            "periodorbit.matching_states",
            f"B values whose state matches the paper's (of {compared})",
            matches,
            **paper.ORBIT_MATCHES.comparison(),
            note="; ".join(listing),
        )
    ]


def fit_resonance(cube, options) -> list[dict]:
    cube = only(cube, keep=("B", "mu_t"))
    modes = int(options.get("resonance_modes", 3))
    linear_B = linear.resonant_B(modes)
    B = values(cube, "B")
    out, found = [], {}
    for mu in values(cube, "mu_t"):
        part = cube.sel(mu_t=mu)
        a = part["amplitude"].values.astype(float)
        a[~converged(part).values] = np.nan
        peaks = log_peaks(B, a)
        for i, target in enumerate(linear_B, start=1):
            if not (B.min() <= target <= B.max()):
                continue
            peak = nearest_peak(peaks, target)
            note = None
            if peak is None:
                # no peak near this resonance (damped away or unresolved): report the grid point closest
                # to B_i with a note, so the number stays finite and the mark says "differs"
                j = int(np.argmin(np.abs(np.log(B / target))))
                peak, note = dict(B=float(B[j]), edge=True), "no resolved peak near B_i; grid value"
            elif peak["edge"]:
                note = "peak at the grid edge (not resolved)"
            found[(mu, i)] = peak["B"]
            out.append(
                quantity(
                    f"resonance.mu{fmt(mu)}.mode{i}",
                    f"resonant B, mode {i}, mu = {fmt(mu)}",
                    peak["B"],
                    **paper.resonance_B(i, target).comparison(),
                    note=note,
                )
            )
    mus = values(cube, "mu_t")
    if mus.size > 1:
        lo, hi = mus.min(), mus.max()
        for i in range(1, modes + 1):
            if (lo, i) in found and (hi, i) in found:
                ratio = found[(hi, i)] / found[(lo, i)]
                if i == 1:
                    out.append(
                        quantity(
                            f"resonance.shift.mode{i}",
                            f"B_peak(mu={fmt(hi)}) / B_peak(mu={fmt(lo)}), mode {i}",
                            ratio,
                            **paper.FIRST_RESONANCE_SHIFT.comparison(),
                        )
                    )
                else:
                    out.append(
                        quantity(
                            f"resonance.shift.mode{i}",
                            f"B_peak(mu={fmt(hi)}) / B_peak(mu={fmt(lo)}), mode {i}",
                            ratio,
                            **paper.HIGHER_RESONANCE_SHIFT.comparison(),
                        )
                    )
    return out


def fit_bistability(cube, options) -> list[dict]:
    cube = only(cube, keep=("A", "B"))
    out, spans = [], {}
    B = values(cube, "B")
    for a in values(cube, "A"):
        part = cube.sel(A=a)
        branches = branch_names(part)
        if len(branches) < 2:
            continue
        amps = []
        for br in branches[:2]:
            sub = by_branch(part, br)
            v = sub["amplitude"].values.astype(float)
            v[~converged(sub).values] = np.nan
            amps.append(v)
        scale = np.nanmax(np.abs(amps)) if np.isfinite(amps).any() else 1.0
        differ = np.abs(amps[0] - amps[1]) > 0.1 * scale
        # the band's width counted in grid steps (the zoom grid is uniform): B[max] - B[min] + step in
        # floating point made two bands of 7 steps differ by 4e-16, and that decided the widening's verdict
        if differ.any():
            index = np.flatnonzero(differ)
            span = int(index.max() - index.min() + 1)
            width = float(span * (B[1] - B[0])) if B.size > 1 else 0.0
            centre = float(np.mean(B[differ]))
        else:
            span, width, centre = 0, 0.0, float("nan")
        spans[float(a)] = span
        out.append(
            quantity(
                f"bistability.A{fmt(a)}.width",
                f"width in B of the two-branch band, A = {fmt(a)}",
                width,
                **paper.BISTABLE_WIDTH.comparison(),
            )
        )
        if np.isfinite(centre):
            out.append(
                quantity(
                    f"bistability.A{fmt(a)}.centre",
                    f"centre of the band, A = {fmt(a)}",
                    centre,
                    **paper.BISTABLE_CENTRE.comparison(),
                )
            )
    if len(spans) > 1:
        lo, hi = min(spans), max(spans)
        ratio = spans[hi] / spans[lo] if spans[lo] > 0 else (math.inf if spans[hi] > 0 else float("nan"))
        out.append(
            quantity(
                "bistability.width_ratio",
                f"band width at A = {fmt(hi)} / at A = {fmt(lo)}",
                ratio if np.isfinite(ratio) else float("nan"),
                **paper.BISTABLE_WIDENING.comparison(),
            )
        )
    return out


def fit_swimming(cube, options) -> list[dict]:
    cube = only(cube, keep=("B", "mu_t"))
    out = []
    B = values(cube, "B")
    for mu_t in values(cube, "mu_t"):
        part = cube.sel(mu_t=mu_t)
        ok = converged(part).values
        power = np.where(ok, part["mean_power"].values, np.nan)
        speed = np.where(ok, part["speed"].values, np.nan)
        if mu_t < paper.SMALL_MU_T.value:
            peak = log_peaks(B, power)
            near = (
                nearest_peak(peak, paper.POWER_PEAK_B.value, factor=paper.POWER_PEAK_SEARCH_FACTOR) or peak[0]
            )
            out.append(
                quantity(
                    f"swimming.mu_t{fmt(mu_t)}.power_peak_B",
                    f"B of the power peak, mu_t = {fmt(mu_t)}",
                    near["B"],
                    **paper.POWER_PEAK_B.comparison(),
                    note="grid edge" if near["edge"] else None,
                )
            )
        if np.isfinite(speed).any():
            # no check of the paper's "about 0.1 body lengths per period": it is said of mu_f and mu_t
            # both of order 1 (a real snake), not of these mu_f = 0.01 curves
            if mu_t >= paper.LARGE_MU_T and B.size > 2:
                ratio = speed[np.argmax(B)] / np.nanmax(speed)
                out.append(
                    quantity(
                        f"swimming.mu_t{fmt(mu_t)}.large_B_speed_ratio",
                        f"-u at the largest B / largest -u, mu_t = {fmt(mu_t)}",
                        ratio,
                        **paper.LARGE_B_SPEED.comparison(),
                    )
                )
    return out


def fit_scaling(cube, options, short=None) -> list[dict]:
    """The mu_t exponents on every protocol side by side: the long and the short run, each fitted over
    mu_t >= mu_t_min and over paper.SCALING_MU_T_RANGE (where docs/protocol.md found the paper's 1/4)."""
    mu_t_min = float(options.get("mu_t_min", 10.0))
    lo, hi = paper.SCALING_MU_T_RANGE
    runs = [("", cube)] + ([("_short", short)] if short is not None else [])
    out = []
    for suffix, c in runs:
        periods, window = c.attrs.get("periods", "?"), c.attrs.get("window", "?")
        for rng, fits, where in (
            ("", scaling_fits(c, mu_t_min=mu_t_min), f"mu_t >= {fmt(mu_t_min)}"),
            ("_range", scaling_fits(c, mu_t_min=lo, mu_t_max=hi), f"{fmt(lo)} <= mu_t <= {fmt(hi)}"),
        ):
            for b, fit in fits.items():
                for key, claim in (("speed", paper.SPEED_EXPONENT), ("power", paper.POWER_EXPONENT)):
                    f = fit[key]
                    if rng and f["points"] < 3:
                        continue  # too few mu_t in the range to fit (the ci grid); the wide fit stays
                    out.append(
                        quantity(
                            f"scaling.B{fmt(b)}.{key}_exponent{suffix}{rng}",
                            f"exponent of {key} vs mu_t, B = {fmt(b)}, {periods} periods, {where}",
                            f["exponent"],
                            interval=f["interval"],
                            **claim.comparison(),
                            note=f"{f['points']} points; run of {periods} periods, last {window} analysed",
                        )
                    )
    cube1 = only(cube, keep=("B", "mu_t"))
    drift = np.abs(cube1["speed_drift"].values) * float(cube.attrs.get("window", 1))
    speed = np.abs(cube1["speed"].values)
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(converged(cube1).values & (speed > 0), drift / speed, np.nan)
    if np.isfinite(relative).any():
        out.append(
            quantity(
                "scaling.speed_change_over_window",
                "largest relative change of -u over the window",
                np.nanmax(relative),
                note="how far from settled the fitted speeds are (mu_f = 0.01)",
            )
        )
    return out


def fit_boundary_layer(cube, options) -> list[dict]:
    curves = boundary_layer_curves(cube, phase_index=int(options.get("boundary_layer_phase", 0)))
    numbers = boundary_layer_fits(curves, xi_max=float(options.get("boundary_layer_xi_max", 2.0)))
    slope, fourth = numbers["slope_exponent"], numbers["fourth_exponent"]
    ratio = numbers["collapse_slope_scaled"] / numbers["collapse_slope_raw"]
    return [
        quantity(
            "boundary_layer.slope_exponent",
            "exponent of rms d_x y vs mu_t",
            slope["exponent"],
            interval=slope["interval"],
            **paper.SLOPE_EXPONENT.comparison(),
        ),
        quantity(
            "boundary_layer.fourth_exponent",
            "exponent of max |d_x^4 y| near the leading edge vs mu_t",
            fourth["exponent"],
            interval=fourth["interval"],
            **paper.FOURTH_EXPONENT.comparison(),
        ),
        quantity(
            "boundary_layer.collapse_ratio",
            "spread of d_x y mu_t^(1/4) on x mu_t^(1/3) / spread of raw d_x y",
            ratio,
            **paper.COLLAPSE.comparison(),
            note=f"measured on x mu_t^(1/3) <= {numbers['xi_max']:.3g}",
        ),
        quantity(
            "boundary_layer.collapse_fourth",
            "spread of d_x^4 y mu_t^(-3/4) on x mu_t^(1/3)",
            numbers["collapse_fourth_scaled"],
            note="0 = perfect collapse",
        ),
    ]


def _edge_quantities(prefix: str, fits: dict, protocol: str, paper_checks: bool) -> list[dict]:
    out = []
    for b, by_key in fits.items():
        for key, label in (("speed", "-u"), ("power", "P"), ("efficiency", "-u / P")):
            fit = by_key[key]
            claim = {"speed": paper.SPEED_EXPONENT, "power": paper.POWER_EXPONENT}.get(key)
            compare = claim.comparison() if (claim is not None and paper_checks) else {}
            out.append(
                quantity(
                    f"{prefix}.B{fmt(b)}.{key}_exponent",
                    f"exponent of {label} vs mu_t, B = {fmt(b)}, {protocol}",
                    fit["exponent"],
                    interval=fit["interval"],
                    note=f"{fit['points']} points",
                    **compare,
                )
            )
    return out


def fit_leading_edge(cube, pinned, short, pinned_short, layer, pitch, resonance, options) -> list[dict]:
    """Beyond the paper (issue 12): clamped against pinned exponents on both protocols, efficiency ratios,
    the pinned boundary layer against its prediction (docs/leading_edge.md), the pitch map's optimum and the
    pinned resonances against tan b = tanh b."""
    lo = float(options.get("edge_mu_t_min", 100.0))
    short_range = paper.SCALING_MU_T_RANGE
    out = []
    for edge, settled_cube, short_cube in (("clamped", cube, short), ("pinned", pinned, pinned_short)):
        out += _edge_quantities(
            f"edges.{edge}.settled",
            edges.edge_scaling_fits(settled_cube, lo),
            f"{edge}, settled, mu_t >= {fmt(lo)}",
            paper_checks=edge == "clamped",
        )
        out += _edge_quantities(
            f"edges.{edge}.short",
            edges.edge_scaling_fits(short_cube, *short_range),
            f"{edge}, {short_cube.attrs.get('periods', '?')} periods, mu_t in "
            f"[{fmt(short_range[0])}, {fmt(short_range[1])}]",
            paper_checks=edge == "clamped",
        )
    clamped_eff = edges.efficiency(only(cube, keep=("B", "mu_t")))
    pinned_eff = edges.efficiency(only(pinned, keep=("B", "mu_t")))
    for b in values(clamped_eff, "B"):
        c, p = clamped_eff.sel(B=b), pinned_eff.sel(B=b, method="nearest")
        both = np.isfinite(c.values) & np.isfinite(p.values)
        if not both.any():
            continue
        i = int(np.nonzero(both)[0][-1])
        m = float(c["mu_t"].values[i])
        out += [
            quantity(
                f"edges.clamped.B{fmt(b)}.efficiency_top",
                f"clamped -u / P at mu_t = {fmt(m)}, B = {fmt(b)}",
                c.values[i],
                note="settled",
            ),
            quantity(
                f"edges.pinned.B{fmt(b)}.efficiency_top",
                f"pinned -u / P at mu_t = {fmt(m)}, B = {fmt(b)}",
                p.values[i],
                note="settled",
            ),
            quantity(
                f"edges.B{fmt(b)}.efficiency_ratio",
                f"pinned / clamped -u / P at mu_t = {fmt(m)}, B = {fmt(b)}",
                p.values[i] / c.values[i],
                note="settled; > 1: the pin is more efficient",
            ),
        ]
    profiles = edges.pinned_layer_profiles(layer)
    if len(profiles) >= 2:
        numbers = edges.pinned_layer_fits(profiles)
        thin = numbers["thin_limit"]
        for prefix, part, where in (
            ("pinned_layer", numbers, f"mu_t {fmt(min(numbers['mu_t']))}-{fmt(max(numbers['mu_t']))}"),
            ("pinned_layer.thin", numbers["thin"], f"layer (B / mu_t)^(1/3) <= {thin:g}"),
        ):
            if part is None:
                continue
            where += f" ({len(part['mu_t'])} mu_t)"
            for key, label, predicted in (
                ("width", "width of the pinned layer (curvature reaching half its largest value)", "-1/3"),
                ("third", "|y_xxx| at the pinned edge (heave-force amplitude / B)", "1/3"),
                ("fourth", "|y_xxxx| at the pinned edge", "2/3"),
                ("curvature", "largest curvature on x <= 0.5", "0"),
            ):
                fit = part[f"{key}_exponent"]
                out.append(
                    quantity(
                        f"{prefix}.{key}_exponent",
                        f"exponent of the {label} vs mu_t, {where}",
                        fit["exponent"],
                        interval=fit["interval"],
                        note=f"predicted {predicted} (docs/leading_edge.md)",
                    )
                )
            out.append(
                quantity(
                    f"{prefix}.collapse_ratio",
                    f"spread of the curvature envelope on x mu_t^(1/3) / its spread on x, {where}",
                    part["collapse_scaled"] / part["collapse_raw"],
                    note=f"< 1: the layer coordinate collapses them; on x mu_t^(1/3) <= {part['xi_max']:.3g}",
                )
            )
    summary = edges.pitch_summary(pitch)
    pitch_B = float(only(pitch, keep=("mu_t", "pitch", "pitch_phase"))["B"].values)
    for m, best in summary["by_mu_t"].items():
        if best is None:
            continue
        near = [b for b in values(pinned_eff, "B") if math.isclose(b, pitch_B, rel_tol=1e-9)]
        at = pinned_eff.sel(B=near[0]).sel(mu_t=m, method="nearest") if near else None
        if at is not None and math.isclose(float(at["mu_t"]), m, rel_tol=1e-6):
            out.append(
                quantity(
                    f"pitch.mu_t{fmt(m)}.pinned_efficiency",
                    f"pinned -u / P at the map's B = {fmt(pitch_B)}, mu_t = {fmt(m)}",
                    float(at),
                    note="settled (pinned_scaling)",
                )
            )
        where = f"pitch {best['pitch']:.3g} rad, phase {best['pitch_phase']:.3g} rad"
        out += [
            quantity(
                f"pitch.mu_t{fmt(m)}.best_efficiency",
                f"best -u / P over the pitch map, mu_t = {fmt(m)}",
                best["efficiency"],
                note=where,
            ),
            quantity(
                f"pitch.mu_t{fmt(m)}.gain",
                f"best / pitch-0 -u / P, mu_t = {fmt(m)}",
                best["gain"],
                note=f"pitch 0: {best['zero_efficiency']:.4g}",
            ),
            quantity(
                f"pitch.mu_t{fmt(m)}.best_pitch",
                f"pitch of the best point, mu_t = {fmt(m)}",
                best["pitch"],
                note=f"phase {best['pitch_phase']:.3g} rad",
            ),
        ]
    for key, label in (
        ("power_exponent_zero", "P exponent between the map's mu_t, pitch 0"),
        ("power_exponent_best", "P exponent between the map's mu_t, at the best point of the larger mu_t"),
        ("speed_exponent_zero", "-u exponent between the map's mu_t, pitch 0"),
        ("speed_exponent_best", "-u exponent between the map's mu_t, at the best point of the larger mu_t"),
    ):
        if key in summary:
            claim = paper.POWER_EXPONENT if key.startswith("power") else paper.SPEED_EXPONENT
            out.append(
                quantity(
                    f"pitch.{key}", label, summary[key], note=f"paper (clamped, pitch 0): {claim.value:.4g}"
                )
            )
    if "wrap_mismatch" in summary:
        out.append(
            quantity(
                "pitch.wrap_mismatch",
                "largest relative -u difference between phase -pi and pi",
                summary["wrap_mismatch"],
                note="the same motion: a check of the map, ~0 expected",
            )
        )
    peaks = edges.pinned_resonance_peaks(resonance)
    for a, share in peaks.pop("with_heave").items():
        out.append(
            quantity(
                f"pinned_resonance.A{fmt(a)}.with_heave",
                f"share of B where the free end moves with the heave (|A_v / A - 1| < 0.01), A = {fmt(a)}",
                share,
                note="the foil turned along the heave: no bending, no resonance",
            )
        )
    for a, rows in peaks.items():
        for row in rows:
            out.append(
                quantity(
                    f"pinned_resonance.A{fmt(a)}.mode{row['mode']}.shift",
                    f"(B_peak / B_{row['mode']} - 1), pinned, A = {fmt(a)}",
                    math.nan if row["shift"] is None else row["shift"],
                    note=f"linear B_{row['mode']} = {row['B_linear']:.4g}"
                    + ("" if row["shift"] is not None else "; no peak within a factor 2.5"),
                )
            )
    # the report's tables hold numbers: a fit the grid cannot give (one mu_t in the range, no peak near a
    # B_i) is left out rather than written as NaN; the report says "n/a" or "no peak" where it is missing
    return [q for q in out if math.isfinite(q["value"])]


#: the band's parts the report speaks of: below the paper's P5 (0.30-0.40, where the paper has sym P1, P3,
#: P9 and non-periodic), the paper's asym P13/P10/P5 stretch (0.40-0.50), the P1 side (0.50 and above)
BAND_RANGES = ((0.30, 0.40), (0.40, 0.50), (0.50, 0.62 + 1e-9))


def fit_band(cube, options, ranges=BAND_RANGES) -> list[dict]:
    """Issue 13, item 6: the A = 0.3, mu = 1 band classified along B (analysis.dynamics.band_staircase):
    fractions of each class (whole range and three parts), lambda_1 of the non-periodic points, the locking
    windows (rotation-number plateaus at p/q, q > 1) with their B widths, where our rotation number passes
    p/N of the paper's period-N states, and the multiplier crossings. Nothing here is compared with a paper
    value: the paper gives no rotation numbers or exponents."""
    band = dynamics.band_staircase(only(cube, keep=("B",)))
    spacing = band["spacing"]
    out = [
        quantity("band.points", "classified points", band["total"], note=f"grid spacing {spacing:.3g}"),
        quantity("band.failed", "failed points (not classified)", band["failed_points"]),
        quantity("band.spacing", "B spacing of the grid", spacing),
        quantity("band.lyapunov_periods", "periods lambda_1 is averaged over (P)", band["lyapunov_periods"]),
    ]
    for name, value in band["fractions"].items():
        out.append(
            quantity(
                f"band.fraction.{name}",
                f"fraction of the points {name}",
                value,
                note=f"{band['counts'][name]} of {band['total']}",
            )
        )
    for lo, hi in ranges:
        part = dynamics.class_fractions(band, lo, hi)
        key = f"band.B{1000 * lo:.0f}_{1000 * hi:.0f}"  # in thousandths: dots would split the key
        for name in ("periodic", "quasiperiodic", "chaotic", "unsettled"):
            out.append(
                quantity(
                    f"{key}.fraction.{name}",
                    f"fraction {name}, {fmt(lo)} <= B < {fmt(round(hi, 6))}",
                    part["fractions"][name],
                    note=f"{part['counts'][name]} of {part['points']}",
                )
            )
    lr = band["lyapunov_range"]
    if lr.get("points"):
        out += [
            quantity(
                "band.lyapunov.min",
                "smallest lambda_1 of the non-periodic points",
                lr["min"],
                note=f"+- {lr['min_error']:.2g} at B = {lr['min_B']:.4g}",
            ),
            quantity(
                "band.lyapunov.max",
                "largest lambda_1 of the non-periodic points",
                lr["max"],
                note=f"+- {lr['max_error']:.2g} at B = {lr['max_B']:.4g}",
            ),
            quantity(
                "band.lyapunov.median",
                "median lambda_1 of the non-periodic points",
                lr["median"],
                note=f"{lr['points']} points",
            ),
            quantity(
                "band.lyapunov.zero_band",
                "non-periodic points with |lambda_1| <= 3 sigma + ln(P)/P",
                lr["within_zero_band"],
                note=f"of {lr['points']}",
            ),
        ]
    for name, value in band["unsettled_split"].items():
        words = {
            "zero": "inside the zero band (rotation number not converged)",
            "negative": "below it (contracting: settling, or a period > 20)",
            "positive": "above it",
        }[name]
        out.append(quantity(f"band.unsettled.{name}", f"unsettled points with lambda_1 {words}", value))
    windows = [w for w in band["windows"] if w["q"] > 1]
    out.append(
        quantity(
            "band.windows",
            "locking windows p/q with q > 1 (rotation-number plateaus)",
            len(windows),
            note="a window needs a periodic point or >= 2 points on p/q",
        )
    )
    for w in windows:
        key = f"band.window.{w['p']}_{w['q']}.B{w['lower']:.4f}"
        where = (
            f"B {w['lower']:.4g}-{w['upper']:.4g}, {w['points']} point(s), "
            f"{'/'.join(w['classes'])}, periods {w['periods']}"
            + (f", symmetric {w['symmetric']}" if w["symmetric"] else "")
        )
        out += [
            quantity(
                f"{key}.width_max",
                f"width of the {w['p']}/{w['q']} window, at most",
                w["width_max"],
                note=where,
            ),
            quantity(f"{key}.width_min", f"width of the {w['p']}/{w['q']} window, at least", w["width_min"]),
        ]
    for w in band["windows"]:
        if w["q"] == 1:
            out.append(
                quantity(
                    f"band.p1.B{w['lower']:.4f}.upper",
                    f"upper end of a period-1 stretch from B = {w['lower']:.4g}",
                    w["upper"],
                    note=f"{w['points']} points, symmetric {w['symmetric']}",
                )
            )
    for s in band["paper_states"]:
        label = state_label(s["period"], s["symmetric"])
        key = f"band.paper.B{fmt(s['paper_B'])}"
        c = s["rotation_crossing"]
        ours = f"ours at B = {s['ours_B']:.4g}: {s['ours_class']}" + (
            f" P{s['ours_period']}"
            if s["ours_period"]
            else f", rotation {s['ours_rotation']:.4f} +- {s['ours_rotation_error']:.1g}"
        )
        paper_label = f"(paper: {label} at B = {fmt(s['paper_B'])})"
        crossing = (
            f"our rotation number is {c['p']}/{c['q']} at B = {c['B']:.4g} ({c['distance']:+.3g} from the"
            f" paper's B, between {'/'.join(c['classes'])} points known to {c['rotation_error']:.1g})"
            if c
            else "our rotation number passes no p/N where it is known"
        )
        if c:
            out.append(
                quantity(
                    f"{key}.crossing_B",
                    f"B where our rotation number is p/{s['period']} {paper_label}",
                    c["B"],
                    note=crossing,
                )
            )
        out.append(
            quantity(
                f"{key}.found",
                f"points of period {s['period']} anywhere in the band {paper_label}",
                len(s["found_at"]),
                note=f"at {', '.join(f'{b:.4g}' for b in s['found_at'][:12]) or 'none'}; {crossing}; {ours}",
            )
        )
    for k, c in enumerate(band["crossings"]):
        out.append(
            quantity(
                f"band.crossing.{k}.{c['kind']}",
                f"|rho_1| = 1 ({c['kind'].replace('_', ' ')}) of a P{c['period']}",
                c["value"],
                note=f"{c['method']} between B = {c['lower']:.4g} and {c['upper']:.4g}",
            )
        )
    # numbers only: what is undefined on a grid (a stretch without points, no p/N crossing) is left out, and
    # said in a note where it matters (the paper states' "found" entries)
    return [q for q in out if math.isfinite(q["value"])]


FITS = {
    "lincomp": fit_lincomp,
    "periodorbit": fit_periodorbit,
    "resonance": fit_resonance,
    "bistability": fit_bistability,
    "swimming": fit_swimming,
    "scaling": fit_scaling,
    "boundary_layer": fit_boundary_layer,
    "leading_edge": fit_leading_edge,
    "band": fit_band,
    "band_fine": lambda cube, options: fit_band(cube, options, ranges=()),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", choices=sorted(FITS))
    parser.add_argument("cubes", nargs="+", help="key=path of each cube the fit reads")
    parser.add_argument("--out", required=True)
    parser.add_argument("--options", default="{}", help="the workflow's config.fits as JSON")
    args = parser.parse_args(argv)
    cubes = dict(item.split("=", 1) for item in args.cubes)
    opened = {k: foilsweep.open_cube(v, chunks=None) for k, v in cubes.items()}  # no dask graph
    options = json.loads(args.options)
    quantities = FITS[args.name](**opened, options=options)
    first = next(iter(opened.values()))
    record = {
        "fit": args.name,
        "cubes": cubes,
        "protocol": {k: c.attrs.get("protocol", "") for k, c in opened.items()},
        "numerics": {k: c.attrs.get("numerics", "") for k, c in opened.items()},
        "foilsweep_version": first.attrs.get("foilsweep_version", foilsweep.__version__),
        "options": options,
        "quantities": quantities,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w") as handle:
        json.dump(record, handle, indent=1, allow_nan=True)
    for q in quantities:
        print(f"{q['key']}: {q['value']:.6g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
