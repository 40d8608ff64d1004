"""Figures of Appendix B (fig:lincomp, fig:lmcompA): trajectories against the linear cantilever solution."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from foilsweep import linear
from foilsweep.analysis.cubes import linear_solution, tip_series
from foilsweep.analysis.derived import amplitude_spectrum

from ._common import LABELS, fmt, log_axes, new_figure, panel_label, styled


@styled
def plot_lincomp(source: xr.Dataset, f_max: float = 4.0) -> Figure:
    """fig:lincomp: (a) free-end y(t), simulation solid, linear solution dashed; (b) their spectra |f^|.

    ``source`` is a trajectory or a one-point cube with ``tip_y`` (see :func:`tip_series`)."""
    runs = tip_series(source)
    if len(runs) != 1:
        raise ValueError(f"fig:lincomp compares one run, got {len(runs)}")
    run = runs[0]
    t, y, A, B, mu = run["t"], run["y"], run["A"], run["B"], run["mu"]
    y_lin = linear_solution(A, B, run["initial"]).tip(t)
    fig, axes = new_figure(1, 2, (7.2, 3.0))
    ax = axes[0, 0]
    ax.plot(t, y, "-", color="k", label="simulation")
    ax.plot(t, y_lin, "--", color="C1", label="linear (Appendix B)")
    ax.set_xlabel(LABELS["t"])
    ax.set_ylabel(r"$y(1, t)$")
    ax.legend(loc="upper right")
    panel_label(ax, 0, rf"$A = {fmt(A)}$, $B = {fmt(B)}$, $\mu = {fmt(mu)}$")
    ax = axes[0, 1]
    for series, style, label in ((y, "-", "simulation"), (y_lin, "--", "linear")):
        f, amp = amplitude_spectrum(t, series)
        keep = f <= f_max
        ax.plot(f[keep], amp[keep], style, color="k" if style == "-" else "C1", label=label)
    for w in linear.omega(3):
        fn = np.sqrt(B) * w**2 / (2 * np.pi)
        if fn <= f_max:
            ax.axvline(fn, color="0.8", linewidth=0.6, zorder=0)
    ax.set_xlabel(LABELS["frequency"])
    ax.set_ylabel(LABELS["spectrum"])
    ax.legend(loc="upper right")
    panel_label(ax, 1, "grey: natural frequencies")
    return fig


@styled
def plot_lmcompA(sources: xr.Dataset | Sequence[xr.Dataset], f_max: float = 4.0) -> Figure:
    """fig:lmcompA: free-end spectrum |f^| for several A from the linearly periodic initial state,
    simulation solid and linear solution dashed. ``sources``: a cube over A, or trajectories."""
    if isinstance(sources, xr.Dataset):
        sources = [sources]
    runs = sorted([r for s in sources for r in tip_series(s)], key=lambda r: r["A"])
    fig, axes = new_figure(1, 1, (4.6, 3.4))
    ax = axes[0, 0]
    for k, run in enumerate(runs):
        t, y, A = run["t"], run["y"], run["A"]
        y_lin = linear_solution(A, run["B"], run["initial"]).tip(t)
        for series, style in ((y, "-"), (y_lin, "--")):
            f, amp = amplitude_spectrum(t, series)
            keep = (f <= f_max) & (f > 0)
            ax.plot(
                f[keep], amp[keep], style, color=f"C{k}", label=rf"$A = {fmt(A)}$" if style == "-" else None
            )
    B = runs[0]["B"] if runs else 1.0
    f1 = np.sqrt(B) * linear.omega(1)[0] ** 2 / (2 * np.pi)
    ax.axvline(f1, color="0.8", linewidth=0.6, zorder=0)
    log_axes(ax, y=True)
    ax.set_xlabel(LABELS["frequency"])
    ax.set_ylabel(LABELS["spectrum"])
    ax.legend(loc="upper right", title="solid: simulation\ndashed: linear")
    panel_label(ax, 0, rf"$B = {fmt(B)}$, $\mu = 0$; grey: first natural frequency")
    return fig
