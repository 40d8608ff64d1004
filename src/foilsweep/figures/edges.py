"""Figures beyond the paper (issue 12): clamped against pinned leading edges, the pitching map, and the
pinned resonances. The numbers come from :mod:`foilsweep.analysis.edges`; these functions only draw."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from foilsweep import linear
from foilsweep.analysis.edges import (
    PINNED_LAYER_EXPONENTS,
    SWIMMING,
    edge_scaling_fits,
    efficiency,
    not_settled,
    pinned_layer_fits,
    pinned_layer_profiles,
    pitch_summary,
)

from ._common import (
    LABELS,
    converged,
    fmt,
    linear_reference,
    log_axes,
    new_figure,
    no_data,
    only,
    panel_label,
    styled,
    values,
)
from .free import PAPER_POWER_EXPONENT, PAPER_SPEED_EXPONENT

EDGE_STYLE = {"clamped": dict(linestyle="-", marker="o"), "pinned": dict(linestyle="--", marker="s")}
QUANTITIES = (
    ("speed", r"$-\bar u$", "speed"),
    ("mean_power", r"$\bar P$", "power"),
    ("efficiency", r"$-\bar u / \bar P$", "efficiency"),
)


def _edge_rows(axes, cubes: dict[str, xr.Dataset], mu_t_min: float) -> None:
    """-u, P and -u / P against mu_t: one colour per B, clamped solid, pinned dashed, open markers where the
    point had not settled; the exponent over mu_t >= mu_t_min in the legend; the paper's clamped laws as grey
    guides. Points that do not swim (-u below analysis.edges.SWIMMING) are left out."""
    for edge, cube in cubes.items():
        cube = only(cube, keep=("B", "mu_t"))
        fits = edge_scaling_fits(cube, mu_t_min)
        eff = efficiency(cube)
        for k, b in enumerate(values(cube, "B")):
            part = cube.sel(B=b)
            mu_t = values(part, "mu_t")
            ok = converged(part).values & (part["speed"].values > SWIMMING)
            # open markers: points that had not settled by the cap (docs/settle.md), so a reader sees which
            # values are still drifting
            unsettled = ok & not_settled(part).values
            for col, (variable, _, key) in enumerate(QUANTITIES):
                v = (eff.sel(B=b) if variable == "efficiency" else part[variable]).values.astype(float)
                slope = fits[float(b)][key]["exponent"]
                axes[col].plot(
                    mu_t[ok],
                    v[ok],
                    color=f"C{k}",
                    markersize=3,
                    label=rf"{edge}, $B = {fmt(b)}$: {slope:.2f}",
                    **EDGE_STYLE[edge],
                )
                if unsettled.any():
                    axes[col].plot(
                        mu_t[unsettled],
                        v[unsettled],
                        linestyle="none",
                        marker=EDGE_STYLE[edge]["marker"],
                        markersize=4,
                        markerfacecolor="w",
                        color=f"C{k}",
                    )
    for col, (variable, ylabel, _) in enumerate(QUANTITIES):
        ax = axes[col]
        log_axes(ax, x=True, y=True)
        ax.set_xlabel(LABELS["mu_t"])
        ax.set_ylabel(ylabel)
        ax.axvline(mu_t_min, color="0.85", linewidth=0.6, zorder=0)
        guide = {"speed": PAPER_SPEED_EXPONENT, "mean_power": PAPER_POWER_EXPONENT}.get(variable)
        if guide is not None and ax.get_lines():
            lo, hi = ax.get_xlim()
            x = np.geomspace(max(lo, mu_t_min), hi, 2)
            y0 = max(float(np.nanmax(line.get_ydata())) for line in ax.get_lines())
            ax.plot(
                x, 1.3 * y0 * (x / x[-1]) ** guide, ":", color="0.4", label=f"paper, clamped: {guide:.3g}"
            )
        ax.legend(fontsize=5, loc="best", title=rf"slope over $\mu_t \geq {fmt(mu_t_min)}$", title_fontsize=5)


@styled
def plot_pinnedscaling(
    cube: xr.Dataset,
    pinned_cube: xr.Dataset,
    short_cube: xr.Dataset,
    pinned_short_cube: xr.Dataset,
    layer_cube: xr.Dataset,
    mu_t_min: float = 100.0,
) -> Figure:
    """fig:pinnedscaling: (a)-(c) -u, P and -u / P against mu_t, clamped beside pinned, on settled runs;
    (d)-(f) the same on the short protocol that reproduces the paper's clamped exponents; (g)-(i) the pinned
    boundary layer: the curvature envelope against x and against x mu_t^(1/3) (the predicted layer
    coordinate), and |y_xxxx| against x mu_t^(1/3) scaled by mu_t^(-2/3) (docs/leading_edge.md); the titles
    give the fitted exponents over all mu_t and over those whose layer (B / mu_t)^(1/3) is thin (<= 0.1)."""
    fig, axes = new_figure(3, 3, (8.4, 8.4))
    for r, (pair, kind) in enumerate(
        (
            ({"clamped": cube, "pinned": pinned_cube}, "settled"),
            ({"clamped": short_cube, "pinned": pinned_short_cube}, "short"),
        )
    ):
        _edge_rows(axes[r], pair, mu_t_min)
        periods = pair["pinned"].attrs.get("periods", "?")
        text = f"settled runs (cap {periods} periods)" if kind == "settled" else f"{periods}-period runs"
        for col in range(3):
            panel_label(axes[r, col], 3 * r + col, text if col == 0 else None)
    profiles = pinned_layer_profiles(layer_cube)
    if len(profiles) < 1:
        for ax in axes[2]:
            no_data(ax)
    else:
        fits = pinned_layer_fits(profiles)
        for k, p in enumerate(profiles):
            c = np.max(p["curvature"][p["x"] <= 0.5])
            xi = p["x"] * p["mu_t"] ** (1 / 3)
            label = rf"$\mu_t = {fmt(p['mu_t'])}$"
            axes[2, 0].plot(p["x"], p["curvature"], color=f"C{k % 8}", label=label)
            keep = xi <= 4.0
            axes[2, 1].plot(xi[keep], p["curvature"][keep] / c, color=f"C{k % 8}")
            axes[2, 2].plot(
                xi[keep],
                p["fourth"][keep] * p["mu_t"] ** -PINNED_LAYER_EXPONENTS["fourth"],
                color=f"C{k % 8}",
            )
        axes[2, 0].set_xlabel(r"$x$")
        axes[2, 0].set_ylabel(r"$\max_t |\partial_x^2 y|$")
        axes[2, 0].legend(fontsize=5)
        axes[2, 1].set_xlabel(r"$x\mu_t^{1/3}$")
        axes[2, 1].set_ylabel(r"$\max_t |\partial_x^2 y|$ / its largest value")
        axes[2, 2].set_xlabel(r"$x\mu_t^{1/3}$")
        axes[2, 2].set_ylabel(r"$\max_t |\partial_x^4 y|\,\mu_t^{-2/3}$")
        thin = fits["thin"] or {}

        def exponents(key):
            both = f"{fits[key]['exponent']:.2f}"
            return both + (f" | thin {thin[key]['exponent']:.2f}" if thin else "")

        panel_label(axes[2, 0], 6, "pinned layer")
        panel_label(axes[2, 1], 7, f"width: {exponents('width_exponent')} (pred. -1/3)")
        panel_label(axes[2, 2], 8, f"edge: {exponents('fourth_exponent')} (pred. 2/3)")
    A = float(only(cube, keep=("B", "mu_t"))["A"].values)
    layer = only(layer_cube, keep=("mu_t",))
    fig.suptitle(
        rf"free base, $A = {fmt(A)}$, $\mu_f = {fmt(float(layer['mu_f'].values))}$; clamped (solid) and"
        rf" pinned (dashed) leading edges, open: not settled; layer at $B = {fmt(float(layer['B'].values))}$;"
        " each from rest",
        fontsize=8,
    )
    return fig


@styled
def plot_pitchmap(cube: xr.Dataset) -> Figure:
    """fig:pitchmap: -u, P and -u / P over pitch amplitude x pitch phase for each mu_t (rows), with the
    most efficient point marked (star) and pitch = 0, the paper's clamp, along the bottom edge."""
    cube = only(cube, keep=("mu_t", "pitch", "pitch_phase"))
    summary = pitch_summary(cube)
    eff = efficiency(cube)
    mu_ts = values(cube, "mu_t")
    fig, axes = new_figure(mu_ts.size, 3, (8.4, 2.7 * mu_ts.size))
    phase = values(cube, "pitch_phase")
    pitch = values(cube, "pitch")
    for r, m in enumerate(mu_ts):
        part = cube.sel(mu_t=m)
        ok = converged(part)
        best = summary["by_mu_t"].get(float(m))
        for col, (variable, label, _) in enumerate(QUANTITIES):
            ax = axes[r, col]
            field = eff.sel(mu_t=m) if variable == "efficiency" else part[variable].where(ok)
            z = field.transpose("pitch", "pitch_phase").values.astype(float)
            if not np.isfinite(z).any():
                no_data(ax)
                continue
            mesh = ax.pcolormesh(phase, pitch, z, shading="nearest", cmap="viridis")
            fig.colorbar(mesh, ax=ax, label=label)
            if best:
                ax.plot(
                    best["pitch_phase"],
                    best["pitch"],
                    marker="*",
                    color="w",
                    markeredgecolor="k",
                    markersize=9,
                    linestyle="none",
                )
            ax.set_xlabel(r"pitch phase (rad)")
            ax.set_ylabel(r"pitch (rad)")
            ax.set_xticks(
                [-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], [r"$-\pi$", r"$-\pi/2$", "0", r"$\pi/2$", r"$\pi$"]
            )
            text = rf"$\mu_t = {fmt(m)}$" if col == 0 else None
            if col == 2 and best:
                text = f"best {best['efficiency']:.3g} = {best['gain']:.2f} x pitch 0"
            panel_label(ax, 3 * r + col, text)
    A = float(cube["A"].values)
    fig.suptitle(
        rf"free base, clamped edge pitching $\theta(0,t) = $ pitch $\sin(2\pi t + $ phase$)$, "
        rf"$A = {fmt(A)}$, "
        rf"$B = {fmt(float(cube['B'].values))}$, $\mu_f = {fmt(float(cube['mu_f'].values))}$",
        fontsize=8,
    )
    return fig


@styled
def plot_pinnedresonance(cube: xr.Dataset) -> Figure:
    """fig:pinnedresonance: A_v / A against B for each A, pinned edge, fixed base, with the linear
    frictionless pinned response (dashed) and the linear resonances B_i (tan beta = tanh beta) marked."""
    cube = only(cube, keep=("A", "B"))
    fig, axes = new_figure(1, 1, (6.0, 3.6))
    ax = axes[0, 0]
    B = values(cube, "B")
    for k, a in enumerate(values(cube, "A")):
        part = cube.sel(A=a)
        ok = converged(part).values
        v = np.where(ok, part["amplitude"].values.astype(float), np.nan) / a
        ax.plot(B, v, "-", marker=".", markersize=3, color=f"C{k}", label=rf"$A = {fmt(a)}$")
        failed = ~ok
        if failed.any():
            ax.plot(
                B[failed],
                np.full(failed.sum(), np.nanmin(v) if np.isfinite(v).any() else 1.0),
                "x",
                color=f"C{k}",
                markersize=3,
            )
    linear_reference(
        ax,
        B,
        lambda b: linear.forced_tip_amplitude(1.0, b, "pinned"),
        linear.pinned_resonant_B(6),
        points=800,
    )
    log_axes(ax, x=True, y=True)
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(r"$A_v / A$")
    ax.legend(loc="upper left", fontsize=6)
    mu = float(np.atleast_1d(cube["mu_t"].values)[0])
    panel_label(ax, 0, rf"pinned leading edge, fixed base, $\mu = {fmt(mu)}$; grey: linear $B_i$ (x: failed)")
    return fig
