"""Figures of the free-locomotion section (leading edge free in x, T(0, t) = 0, mu_f != mu_t), from cubes."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

# the reductions of cubes these figures draw (moved to foilsweep.analysis.cubes; re-exported by name)
from foilsweep.analysis import paper
from foilsweep.analysis.cubes import (  # noqa: F401
    LAYER_FOURTH_SCALE,
    LAYER_SLOPE_SCALE,
    LAYER_X_SCALE,
    boundary_layer_curves,
    boundary_layer_fits,
    scaling_fits,
)

from ._common import (
    LABELS,
    converged,
    draw_shapes,
    fmt,
    log_axes,
    new_figure,
    no_data,
    only,
    panel_label,
    styled,
    values,
)

# the paper's exponents (foilsweep.analysis.paper), under the names this module has always had
PAPER_SPEED_EXPONENT = paper.SPEED_EXPONENT.value
PAPER_POWER_EXPONENT = paper.POWER_EXPONENT.value
SLOPE_EXPONENT = paper.SLOPE_EXPONENT.value  # d_x y ~ mu_t^(-1/4)
FOURTH_EXPONENT = paper.FOURTH_EXPONENT.value  # d_x^4 y ~ mu_t^(3/4)
WIDTH_EXPONENT = paper.WIDTH_EXPONENT.value  # boundary-layer width ~ mu_t^(-1/3)


def _curves_vs_B(ax, cube: xr.Dataset, variable: str, series_dim: str, label: str, log_y: bool) -> None:
    for k, value in enumerate(values(cube, series_dim)):
        part = cube.sel({series_dim: value})
        B = values(part, "B")
        v = part[variable].values.astype(float).copy()
        v[~converged(part).values] = np.nan
        order = np.argsort(B)
        ax.plot(
            B[order],
            v[order],
            "-",
            marker=".",
            markersize=3,
            color=f"C{k % 8}",
            label=label.format(fmt(value)),
        )
    log_axes(ax, x=True, y=log_y)
    ax.set_xlabel(LABELS["B"])


def _mu_f_text(cube: xr.Dataset) -> str:
    mu_f = np.unique(np.asarray(cube["mu_f"].values, dtype=float)) if "mu_f" in cube else []
    return rf"$\mu_f = {fmt(mu_f[0])}$" if len(mu_f) == 1 else ""


@styled
def plot_SwimBvsMut(cube: xr.Dataset) -> Figure:
    """fig:SwimBvsMut: (a) speed -u vs B and (b) mean input power P vs B, one curve per mu_t."""
    cube = only(cube, keep=("B", "mu_t"))
    fig, axes = new_figure(1, 2, (7.2, 3.2))
    _curves_vs_B(axes[0, 0], cube, "speed", "mu_t", r"$\mu_t = {}$", log_y=False)
    axes[0, 0].axhline(0, color="0.7", linewidth=0.5)
    axes[0, 0].set_ylabel(LABELS["speed"])
    _curves_vs_B(axes[0, 1], cube, "mean_power", "mu_t", r"$\mu_t = {}$", log_y=True)
    axes[0, 1].set_ylabel(LABELS["power"])
    axes[0, 1].legend(loc="best", ncol=2)
    A = float(cube["A"].values)
    panel_label(axes[0, 0], 0, rf"$A = {fmt(A)}$, {_mu_f_text(cube)}")
    panel_label(axes[0, 1], 1)
    return fig


@styled
def plot_SwimBvsA(cube: xr.Dataset, mu_t_values: tuple[float, float] = (1.0, 100.0)) -> Figure:
    """fig:SwimBvsA: speed -u and power P vs B for each A at two mu_t: (a), (b) at the first, (c), (d) at
    the second."""
    cube = only(cube, keep=("A", "B", "mu_t"))
    fig, axes = new_figure(2, 2, (7.2, 6.0))
    for row, mu_t in enumerate(mu_t_values):
        part = cube.sel(mu_t=mu_t, method="nearest")
        actual = float(part["mu_t"].values)
        _curves_vs_B(axes[row, 0], part, "speed", "A", r"$A = {}$", log_y=False)
        axes[row, 0].axhline(0, color="0.7", linewidth=0.5)
        axes[row, 0].set_ylabel(LABELS["speed"])
        _curves_vs_B(axes[row, 1], part, "mean_power", "A", r"$A = {}$", log_y=True)
        axes[row, 1].set_ylabel(LABELS["power"])
        panel_label(axes[row, 0], 2 * row, rf"$\mu_t = {fmt(actual)}$, {_mu_f_text(part)}")
        panel_label(axes[row, 1], 2 * row + 1, rf"$\mu_t = {fmt(actual)}$")
    axes[0, 1].legend(loc="best", ncol=2)
    return fig


def _swim_panel(ax, cube: xr.Dataset, B_values, gap: float = 0.15) -> None:
    """Snapshots over one period and the leading-edge path for several B, stacked vertically (each row as
    tall as its own motion plus ``gap``), with a copy re-centred on the leading edge to the right."""
    ok = converged(cube)
    top = 0.0
    for b in B_values:
        point = cube.sel(B=b, method="nearest")
        label = rf"$B = {fmt(float(point['B'].values))}$"
        if not bool(ok.sel(B=b, method="nearest")):
            ax.text(0.5, top - 0.2, f"{label}: failed", ha="center", color="0.5")
            top -= 0.4 + gap
            continue
        sx, sy = point["shape_x"].values, point["shape_y"].values
        dy = top - float(np.max(sy))
        left = float(np.min(sx))
        draw_shapes(ax, sx - left, sy, dy=dy, leading_edge=True, recentre=float(np.max(sx) - left) + 0.3)
        ax.text(0.0, dy + float(np.max(sy)), label, ha="left", va="bottom", fontsize=7)
        top = dy + float(np.min(sy)) - gap
    ax.set_xlabel(LABELS["x"] + r" (left: as moved, right: re-centred)")
    ax.set_ylabel(LABELS["y"] + " (rows offset)")


@styled
def plot_SwimMode(
    cube: xr.Dataset,
    mu_t_values=(1.0, 10.0, 100.0),
    B_values=(0.5, 2.5, 10.0),
    contour_point: tuple[float, float] = (10.0, 100.0),
) -> Figure:
    """fig:SwimMode: (a)-(c) one period of snapshots and the leading-edge path (red) for each B, one panel
    per mu_t; (d) contours of y(x - X0, t) over one period at (B, mu_t) = ``contour_point``."""
    cube = only(cube, keep=("B", "mu_t"))
    fig, axes = new_figure(2, 2, (7.6, 6.4))
    for k, mu_t in enumerate(mu_t_values):
        ax = axes.flat[k]
        part = cube.sel(mu_t=mu_t, method="nearest")
        _swim_panel(ax, part, B_values)
        panel_label(ax, k, rf"$\mu_t = {fmt(float(part['mu_t'].values))}$")
    ax = axes[1, 1]
    point = cube.sel(B=contour_point[0], mu_t=contour_point[1], method="nearest")
    if not bool(converged(point)):
        no_data(ax, "failed")
    else:
        sx, sy = point["shape_x"].values, point["shape_y"].values
        phase = np.asarray(point["phase"].values, dtype=float)
        X = sx - sx[:, :1]
        T = np.broadcast_to(phase[:, None], X.shape)
        contours = ax.contour(X, T, sy, levels=15, linewidths=0.7, cmap="coolwarm")
        fig.colorbar(contours, ax=ax, label=LABELS["y"])
    ax.set_xlabel(r"$x - X_0(t)$")
    ax.set_ylabel(r"$t$ (phase in the period)")
    panel_label(ax, 3, rf"$y(x,t)$, $B = {fmt(contour_point[0])}$, $\mu_t = {fmt(contour_point[1])}$")
    return fig


@styled
def plot_SwimModeA(cube: xr.Dataset, B_values=(1.8, 2.5)) -> Figure:
    """fig:SwimModeA: one period of snapshots and the leading-edge path at the reverse-motion B and the
    resonant B; the speed -u of each point is printed (negative = rightward)."""
    cube = only(cube, keep=("B",))
    fig, axes = new_figure(1, 2, (7.2, 3.0))
    ok = converged(cube)
    for k, b in enumerate(B_values):
        ax = axes[0, k]
        point = cube.sel(B=b, method="nearest")
        ax.set_xlabel(LABELS["x"])
        ax.set_ylabel(LABELS["y"])
        if not bool(ok.sel(B=b, method="nearest")):
            no_data(ax, "failed")
            panel_label(ax, k)
            continue
        draw_shapes(ax, point["shape_x"].values, point["shape_y"].values, leading_edge=True)
        speed = float(point["speed"].values)
        panel_label(ax, k, rf"$B = {fmt(float(point['B'].values))}$, $-\bar u = {speed:.3g}$")
    A = float(cube["A"].values)
    mu_t = float(cube["mu_t"].values)
    fig.suptitle(rf"$A = {fmt(A)}$, $\mu_t = {fmt(mu_t)}$, {_mu_f_text(cube)}; red: leading edge", fontsize=9)
    return fig


#: the mu_t range of the protocol under which the paper's exponents were reproduced (docs/protocol.md)
PROTOCOL_MU_T_RANGE = paper.SCALING_MU_T_RANGE


def _scaling_row(axes, cube: xr.Dataset, mu_t_min: float, mu_t_range: tuple[float, float], label: str):
    """One row of fig:mutscaling: -u and P vs mu_t for each B, slopes over mu_t >= mu_t_min and over
    mu_t_range in the legend, the paper's slopes dashed, the range shaded."""
    wide = scaling_fits(cube, mu_t_min)
    narrow = scaling_fits(cube, *mu_t_range)
    mu_t = values(cube, "mu_t")
    for col, (variable, key, slope, ylabel) in enumerate(
        (
            ("speed", "speed", PAPER_SPEED_EXPONENT, r"$\log_{10}(-\bar u)$"),
            ("mean_power", "power", PAPER_POWER_EXPONENT, r"$\log_{10}\bar P$"),
        )
    ):
        ax = axes[col]
        top = []
        for k, b in enumerate(values(cube, "B")):
            part = cube.sel(B=b)
            v = part[variable].values.astype(float)
            ok = converged(part).values & (v > 0)
            a, c = wide[float(b)][key]["exponent"], narrow[float(b)][key]["exponent"]
            ax.plot(
                np.log10(mu_t[ok]),
                np.log10(v[ok]),
                "-o",
                markersize=3,
                color=f"C{k}",
                label=rf"$B = {fmt(b)}$: {a:.2f} | {c:.2f}",
            )
            if ok.any():
                top.append(np.log10(v[ok]).max())
        if top and mu_t.size > 1:
            lx = np.log10(np.array([max(mu_t.min(), mu_t_min), mu_t.max()]))
            ax.plot(
                lx, max(top) + 0.15 + slope * (lx - lx[-1]), "--", color="0.3", label=f"paper: {slope:.3g}"
            )
        ax.axvspan(*np.log10(mu_t_range), color="0.93", zorder=0)
        shaded = f"[{fmt(mu_t_range[0])}, {fmt(mu_t_range[1])}]"
        ax.axvline(np.log10(mu_t_min), color="0.85", linewidth=0.6, zorder=0)
        ax.set_xlabel(r"$\log_{10}\mu_t$")
        ax.set_ylabel(ylabel)
        ax.legend(
            loc="upper left",
            fontsize=5.5,
            title=rf"slope: $\mu_t \geq {fmt(mu_t_min)}$ | shaded {shaded}",
            title_fontsize=5.5,
        )
        ax.set_title(label, fontsize=8)


@styled
def plot_mutscaling(
    cube: xr.Dataset,
    mu_t_min: float = 10.0,
    short_cube: xr.Dataset | None = None,
    mu_t_range: tuple[float, float] = PROTOCOL_MU_T_RANGE,
) -> Figure:
    """fig:mutscaling: (a) log10(-u) and (b) log10(P) vs log10 mu_t for each B, with the paper's
    mu_t^(1/4) and mu_t^(5/12) laws dashed and the exponents fitted over mu_t >= mu_t_min and over
    ``mu_t_range`` (shaded) in the legend. ``short_cube`` (same grid, a shorter run) is a second row, (c)
    and (d), each row labelled with its protocol: the exponents depend on the run length (docs/protocol.md),
    so both are shown side by side."""
    cube = only(cube, keep=("B", "mu_t"))
    rows = [cube] + ([only(short_cube, keep=("B", "mu_t"))] if short_cube is not None else [])
    fig, axes = new_figure(len(rows), 2, (7.2, 3.3 * len(rows)))
    for r, c in enumerate(rows):
        periods, window = c.attrs.get("periods", "?"), c.attrs.get("window", "?")
        kind = "long run" if r == 0 else "short run"
        _scaling_row(axes[r], c, mu_t_min, mu_t_range, f"{kind}: {periods} periods, last {window} analysed")
        for col in range(2):
            panel_label(axes[r, col], 2 * r + col)
    A = float(cube["A"].values)
    fig.suptitle(rf"$A = {fmt(A)}$, {_mu_f_text(cube)}; each from rest", fontsize=9)
    return fig


@styled
def plot_boundarylayer(cube: xr.Dataset, phase_index: int = 0, xi_max: float = 6.0) -> Figure:
    """fig:boundarylayer: (a) d_x y vs x; (b) d_x y mu_t^(1/4) vs x mu_t^(1/3); (c) d_x^4 y mu_t^(-3/4)
    vs x mu_t^(1/3), one curve per mu_t, at one phase of the period."""
    curves = boundary_layer_curves(cube, phase_index)
    fig, axes = new_figure(1, 3, (8.4, 3.0))
    for k, c in enumerate(curves):
        color = f"C{k % 8}"
        xi = c["x"] * c["mu_t"] ** LAYER_X_SCALE
        label = rf"$\mu_t = {fmt(c['mu_t'])}$"
        axes[0, 0].plot(c["x"], c["dydx"], color=color, label=label)
        keep = xi <= xi_max
        axes[0, 1].plot(xi[keep], c["dydx"][keep] * c["mu_t"] ** LAYER_SLOPE_SCALE, color=color)
        axes[0, 2].plot(xi[keep], c["d4y"][keep] * c["mu_t"] ** LAYER_FOURTH_SCALE, color=color)
    if not curves:
        for ax in axes.flat:
            no_data(ax)
    axes[0, 0].set_xlabel(r"$x$")
    axes[0, 0].set_ylabel(r"$\partial_x y$")
    axes[0, 1].set_xlabel(r"$x\mu_t^{1/3}$")
    axes[0, 1].set_ylabel(r"$\partial_x y\,\mu_t^{1/4}$")
    axes[0, 2].set_xlabel(r"$x\mu_t^{1/3}$")
    axes[0, 2].set_ylabel(r"$\partial_x^4 y\,\mu_t^{-3/4}$")
    axes[0, 0].legend(loc="best")
    for k, ax in enumerate(axes.flat):
        panel_label(ax, k)
    cube1 = only(cube, keep=("mu_t",))
    fig.suptitle(
        rf"$B = {fmt(float(cube1['B'].values))}$, $A = {fmt(float(cube1['A'].values))}$, "
        rf"{_mu_f_text(cube1)}, snapshot at phase index {phase_index}",
        fontsize=9,
    )
    return fig
