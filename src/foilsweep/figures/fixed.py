"""Figures of the fixed-base sections (X0 = 0, one friction coefficient mu = mu_t = mu_f), from cubes."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from foilsweep import linear
from foilsweep.analysis import paper
from foilsweep.analysis.cubes import point_state, settled_summary

from ._common import (
    BRANCH_LINESTYLE,
    FAILED_STYLE,
    LABELS,
    PERIODIAG_STATES,
    PERIODIAGA_STATES,
    branch_names,
    by_branch,
    converged,
    draw_shapes,
    fmt,
    linear_reference,
    log_axes,
    new_figure,
    no_data,
    only,
    panel_label,
    state_handles,
    state_label,
    state_style,
    styled,
    values,
)

# fig:periodorbit and fig:FreqMu1A0.3: the state the paper reports at each B (A = 0.3, mu = 1)
PAPER_ORBIT_STATES = paper.ORBIT_STATES


def _state_scatter(ax, cube: xr.Dataset, xdim: str, ydim: str) -> tuple[list, bool]:
    """Draw one marker per (xdim, ydim) point of a 2-D cube slice; return the states seen and any failure."""
    ok = converged(cube).transpose(xdim, ydim).values
    period = cube["period"].transpose(xdim, ydim).values
    symmetric = cube["symmetric"].transpose(xdim, ydim).values
    xs, ys = values(cube, xdim), values(cube, ydim)
    groups: dict[str, list] = {}
    styles: dict[str, dict] = {}
    seen = []
    failed = False
    for i, xv in enumerate(xs):
        for j, yv in enumerate(ys):
            if not ok[i, j]:
                groups.setdefault("failed", []).append((xv, yv))
                styles["failed"] = FAILED_STYLE
                failed = True
                continue
            p = int(period[i, j]) if np.isfinite(period[i, j]) else 0
            state = (p, bool(symmetric[i, j]) if p > 0 else None)
            style = state_style(*state)
            groups.setdefault(style["label"], []).append((xv, yv))
            styles[style["label"]] = style
            seen.append(state)
    for label, points in groups.items():
        style = dict(styles[label])
        style.pop("label")
        pts = np.array(points)
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", markersize=6, **style)
    return seen, failed


def _spans_decades(cube: xr.Dataset, dim: str) -> bool:
    v = values(cube, dim)
    v = v[v > 0]
    return v.size > 1 and float(np.log10(v.max() / v.min())) > 1


def _periodicity_diagram(
    cube: xr.Dataset, xdim: str, fixed: dict, caption_states: list, split: float, xlabel: str
) -> Figure:
    cube = only(cube, keep=(xdim, "mu_t"), **fixed)
    fig, axes = new_figure(1, 2, (7.2, 3.2))
    mu = values(cube, "mu_t")
    parts = [
        ("mu_t", mu < split, rf"$\mu < {fmt(split)}$"),
        ("mu_t", mu >= split, rf"$\mu \geq {fmt(split)}$"),
    ]
    seen_all, failed_all = [], False
    for k, (ax, (_, mask, title)) in enumerate(zip(axes.flat, parts, strict=True)):
        panel_label(ax, k, title)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(LABELS["mu"])
        if not mask.any():
            no_data(ax)
            continue
        part = cube.isel(mu_t=np.flatnonzero(mask))
        seen, failed = _state_scatter(ax, part, xdim, "mu_t")
        seen_all += seen
        failed_all |= failed
        wide = [
            d for d, data in (("y", part), ("x", cube)) if _spans_decades(data, "mu_t" if d == "y" else xdim)
        ]
        log_axes(ax, x="x" in wide, y="y" in wide)
    extra = [s for s in seen_all if state_label(*s) not in {state_label(*c) for c in caption_states}]
    handles = state_handles(
        list(caption_states) + sorted(set(extra), key=lambda s: (s[0], not s[1])), failed=failed_all
    )
    fig.legend(handles=handles, loc="outside right center", title="state after the run")
    return fig


#: what the two periodicity diagrams differ in: the swept axis, the fixed parameter, the caption's states
_PERIODICITY_DIAGRAMS = {
    "periodiag": ("B", "A", PERIODIAG_STATES),
    "periodiagA": ("A", "B", PERIODIAGA_STATES),
}


def _plot_periodicity(label: str, cube: xr.Dataset, split: float) -> Figure:
    xdim, fixed_dim, states = _PERIODICITY_DIAGRAMS[label]
    value = float(cube[fixed_dim].values.flat[0])
    fig = _periodicity_diagram(cube, xdim, {}, states, split, LABELS[xdim])
    fig.suptitle(rf"Periodicity, ${fixed_dim} = {fmt(value)}$, {_run_note(cube)}", fontsize=9)
    return fig


@styled
def plot_periodiag(cube: xr.Dataset, split: float = 1.0, band_cube: xr.Dataset | None = None) -> Figure:
    """fig:periodiag: state after the run on the (B, mu) plane at fixed A; (a) mu < split, (b) mu >= split.

    With ``band_cube`` (a ``dynamics: {floquet: true}`` cube along B at one mu and the same A, e.g. the
    band_staircase sweep), its non-periodic points are drawn at their own mu, small, by class (quasiperiodic,
    chaotic, unsettled) in the panel that holds that mu: where this diagram can only say "non-periodic". The
    diagram's grid has no row at the band's mu = 1 (its rows are 1/6 decade apart), so the strip sits between
    rows, at its true mu, rather than on a neighbouring row's markers."""
    fig = _plot_periodicity("periodiag", cube, split)
    if band_cube is not None:
        from foilsweep.analysis.dynamics import band_staircase

        from .dynamics import CLASS_STYLE

        band_cube = only(band_cube, keep=("B",))
        band = band_staircase(band_cube)
        mu = float(np.atleast_1d(band_cube["mu_t"].values)[0])
        ax = panels_of(fig)[0 if mu < split else 1]
        handles = []
        for name in ("quasiperiodic", "chaotic", "unsettled"):
            mask = band["dynamics"] == name
            if not mask.any():
                continue
            style = dict(CLASS_STYLE[name], markersize=2.5, linestyle="none")
            ax.plot(band["B"][mask], np.full(int(mask.sum()), mu), **style)
            handles.append(Line2D([], [], label=f"band cube, mu = {fmt(mu)}: {name}", **style))
        low, high = ax.get_ylim()
        if not low < mu < high:  # the band's mu at the panel's edge (mu = split): keep it inside
            ax.set_ylim(min(low, mu / 1.05), max(high, mu * 1.05))
        if handles:
            fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=6)
    return fig


def panels_of(fig: Figure) -> list:
    """The figure's panel axes, in panel order (those whose title carries a "(a)" tag)."""
    return [ax for ax in fig.axes if ax.get_title(loc="left").startswith("(")]


@styled
def plot_periodiagA(cube: xr.Dataset, split: float = 1.0) -> Figure:
    """fig:periodiagA: state after the run on the (A, mu) plane at fixed B; two mu ranges."""
    return _plot_periodicity("periodiagA", cube, split)


def _run_note(cube: xr.Dataset) -> str:
    """Protocol note for titles: periods simulated and window analysed, when the cube says."""
    config = cube.attrs.get("config")
    periods = cube.attrs.get("periods")
    window = cube.attrs.get("window")
    if isinstance(config, dict):
        periods = periods or config.get("periods")
        window = window or config.get("window")
    parts = []
    stopped = _settled_share(cube)
    if periods and stopped:
        parts.append(f"up to {periods} periods ({stopped} stopped settled)")
    elif periods:
        parts.append(f"{periods} periods")
    if window:
        parts.append(f"last {window} analysed")
    return ", ".join(parts) if parts else "run length as in the cube"


def _settled_share(cube: xr.Dataset) -> str:
    """ "k of m points" that stopped settled before the cap, or "" when none did (a fixed-length cube)."""
    summary = settled_summary(cube)
    if not summary or not summary["stopped_early"]:
        return ""
    return f"{summary['stopped_early']} of {summary['converged']} points"


@styled
def plot_FreqMu1A03(cube: xr.Dataset, f_max: float = 4.0, band_cube: xr.Dataset | None = None) -> Figure:
    """fig:FreqMu1A0.3: (a) per-period positive and negative free-end maxima A_v vs B;
    (b) free-end spectrum vs B, each normalised by that B's largest A_v.

    With ``band_cube`` (a cube made with ``dynamics: {floquet: true}`` on the same A and mu, e.g. the
    band_staircase sweep), a strip above the maxima in (a) marks its state class at each of its B (periodic,
    quasiperiodic, chaotic, unsettled) where the paper has one word, "non-periodic"."""
    cube = only(cube, keep=("B",))
    fig, axes = new_figure(1, 2, (7.2, 3.2))
    ax = axes[0, 0]
    B = values(cube, "B")
    ok = converged(cube).values
    for name, color in (("amplitude_positive", "k"), ("amplitude_negative", "C1")):
        data = cube[name].transpose("B", ...).values
        for i in np.flatnonzero(ok):
            v = data[i][np.isfinite(data[i])]
            ax.plot(np.full(v.size, B[i]), v, ".", color=color, markersize=2)
    ax.plot([], [], ".", color="k", label="positive maxima")
    ax.plot([], [], ".", color="C1", label="negative maxima")
    if (~ok).any():
        style = {k: v for k, v in FAILED_STYLE.items() if k != "label"}
        ax.plot(B[~ok], np.zeros(int((~ok).sum())), linestyle="none", markersize=6, label="failed", **style)
    if band_cube is not None:
        # imported here: only this figure draws classes, so only its rule lists figures/dynamics.py and
        # analysis/dynamics.py among its code inputs (workflows/lib/paths.py FIGURE_CODE)
        from foilsweep.analysis.dynamics import band_staircase

        from .dynamics import draw_class_rows

        band = band_staircase(only(band_cube, keep=("B",)))
        rows = len({str(c) for c in band["dynamics"]})
        low, high = ax.get_ylim()
        room = 0.06 + 0.04 * rows  # the rows' share of the panel's height, above the maxima
        ax.set_ylim(low, low + (high - low) / (1 - room))
        draw_class_rows(ax, band, top=0.97, step=0.04)
        ax.text(
            0.99,
            0.99 - room,
            rf"state class, band cube ($\Delta B = {band['spacing']:.2g}$)",
            transform=ax.transAxes,
            fontsize=5,
            ha="right",
            va="bottom",
        )
    ax.legend(loc="lower right", fontsize=6, markerscale=2)
    ax.axhline(0.0, color="0.7", linewidth=0.5)
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(LABELS["amplitude"])
    panel_label(ax, 0, "free-end maxima, each period")
    ax = axes[0, 1]
    spec = cube["spectrum"].transpose("B", "frequency")
    f = values(cube, "frequency")
    scale = np.nanmax(
        np.abs(
            np.stack(
                [
                    cube["amplitude_positive"].transpose("B", ...).values,
                    cube["amplitude_negative"].transpose("B", ...).values,
                ],
                -1,
            ).reshape(B.size, -1)
        ),
        axis=1,
    )
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    norm = spec.values / scale[:, None]
    keep = f <= f_max
    with np.errstate(divide="ignore"):
        image = np.log10(np.where(norm > 0, norm, np.nan))[:, keep]
    order = np.argsort(B)
    mesh = ax.pcolormesh(B[order], f[keep], image[order].T, shading="nearest", cmap="magma")
    fig.colorbar(mesh, ax=ax, label=r"$\log_{10}$(spectrum / max $A_v$)")
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(LABELS["frequency"])
    panel_label(ax, 1, "free-end spectrum")
    A = float(cube["A"].values)
    mu = float(cube["mu_t"].values)
    fig.suptitle(rf"Bifurcation diagram, $A = {fmt(A)}$, $\mu = {fmt(mu)}$, {_run_note(cube)}", fontsize=9)
    return fig


@styled
def plot_periodorbit(cube: xr.Dataset) -> Figure:
    """fig:periodorbit: for each B (up to 10), snapshots of the foil and the free-end phase plot
    (y_t vs y), laid out as the paper: rows 1 and 3 snapshots, rows 2 and 4 phase plots."""
    cube = only(cube, keep=("B",))
    B = np.sort(values(cube, "B"))[::-1][:10]
    fig, axes = new_figure(4, 5, (9.5, 7.6))
    ok = converged(cube)
    for k, b in enumerate(B):
        point = cube.sel(B=b)
        row, col = 2 * (k // 5), k % 5
        snap, phase = axes[row, col], axes[row + 1, col]
        nearest = min(PAPER_ORBIT_STATES, key=lambda v: abs(v - b))
        paper_text = state_label(*PAPER_ORBIT_STATES[nearest]) if abs(nearest - b) < 1e-9 else "-"
        if not bool(ok.sel(B=b)):
            no_data(snap, "failed")
            no_data(phase, "failed")
        else:
            draw_shapes(snap, point["shape_x"].values, point["shape_y"].values)
            phase.plot(point["tip_y"].values, point["tip_y_t"].values, color="k", linewidth=0.5)
            ours = state_label(*point_state(point))
            snap.set_title(
                f"({chr(97 + k if k < 5 else 102 + k)}) $B={fmt(b)}$\n{ours} (paper: {paper_text})",
                loc="left",
                fontsize=7,
            )
        phase.set_title(f"({chr(102 + k if k < 5 else 107 + k)})", loc="left", fontsize=7)
        snap.set_xlabel(LABELS["x"])
        snap.set_ylabel(LABELS["y"])
        phase.set_xlabel(LABELS["y"])
        phase.set_ylabel(LABELS["y_t"])
    for k in range(B.size, 10):
        row, col = 2 * (k // 5), k % 5
        no_data(axes[row, col])
        no_data(axes[row + 1, col])
    A = float(cube["A"].values)
    mu = float(cube["mu_t"].values)
    fig.suptitle(rf"Snapshots and free-end phase plots, $A = {fmt(A)}$, $\mu = {fmt(mu)}$", fontsize=9)
    return fig


def _amplitude_curves(
    ax, cube: xr.Dataset, series_dim: str, symmetric_p1_only: bool = False, label_fmt: str = r"$\mu = {}$"
) -> None:
    """A_v vs B, one curve per value of ``series_dim`` (and per continuation branch)."""
    for k, value in enumerate(values(cube, series_dim)):
        part = cube.sel({series_dim: value})
        for branch in branch_names(part):
            sub = by_branch(part, branch)
            B = values(sub, "B")
            a = sub["amplitude"].values.astype(float).copy()
            ok = converged(sub).values
            mask = ok.copy()
            if symmetric_p1_only:
                mask &= (sub["period"].values == 1) & sub["symmetric"].values.astype(bool)
                # the other converged states as faint open markers: where the paper's curve ends, and why
                other = ok & ~mask
                ax.plot(
                    B[other],
                    a[other],
                    linestyle="none",
                    marker="o",
                    markersize=3,
                    markerfacecolor="none",
                    markeredgewidth=0.5,
                    color=f"C{k}",
                    alpha=0.5,
                )
            a[~mask] = np.nan
            order = np.argsort(B)
            label = label_fmt.format(fmt(value)) if branch in (None, "forward") else None
            ax.plot(
                B[order],
                a[order],
                BRANCH_LINESTYLE.get(branch, ":"),
                color=f"C{k}",
                marker=".",
                markersize=3,
                label=label,
            )


@styled
def plot_resonancemu(cube: xr.Dataset, modes_cube: xr.Dataset) -> Figure:
    """fig:resonancemu: (a) A_v vs B for each mu with the linear mu = 0 curve dashed and the linear
    resonances B_i = 4π²/omega_i^4 marked; (b)-(e) one-period snapshots at the modes cube's B values."""
    cube = only(cube, keep=("B", "mu_t"))
    modes_cube = only(modes_cube, keep=("B",))
    fig = Figure(figsize=(7.2, 6.0), layout="constrained")
    grid = fig.add_gridspec(2, 4, height_ratios=[1.5, 1])
    ax = fig.add_subplot(grid[0, :])
    _amplitude_curves(ax, cube, "mu_t")
    A = float(cube["A"].values)
    B = values(cube, "B")
    linear_reference(ax, B, lambda b: linear.amplitude_curve(A, b), linear.resonant_B(6))
    log_axes(ax, x=True, y=True)
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(LABELS["amplitude"])
    ax.legend(loc="upper left")
    panel_label(ax, 0, rf"$A = {fmt(A)}$")
    snaps = np.sort(values(modes_cube, "B"))[::-1][:4]
    ok = converged(modes_cube)
    for k in range(4):
        sax = fig.add_subplot(grid[1, k])
        sax.set_xlabel(LABELS["x"])
        sax.set_ylabel(LABELS["y"])
        if k >= snaps.size or not bool(ok.sel(B=snaps[k])):
            no_data(sax)
            panel_label(sax, k + 1)
            continue
        point = modes_cube.sel(B=snaps[k])
        draw_shapes(sax, point["shape_x"].values, point["shape_y"].values)
        panel_label(sax, k + 1, rf"$B = {fmt(snaps[k])}$, $\mu = {fmt(float(point['mu_t'].values))}$")
    return fig


@styled
def plot_resonanceA(
    cube: xr.Dataset, zoom_cube: xr.Dataset, snapshot_A: float = 0.3, snapshot_B: float = 3.05
) -> Figure:
    """fig:resonanceA: (a) A_v vs B for each A, symmetric period-1 states only; (b) the continuation
    branches near the first resonance; (c), (d) one-period snapshots on the lower and upper branch."""
    cube = only(cube, keep=("A", "B") + (("branch",) if "branch" in cube.dims else ()))
    zoom = only(zoom_cube, keep=("A", "B"))
    fig, axes = new_figure(2, 2, (7.2, 6.0))
    ax = axes[0, 0]
    _amplitude_curves(ax, cube, "A", symmetric_p1_only=True, label_fmt=r"$A = {}$")
    log_axes(ax, x=True, y=True)
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(LABELS["amplitude"])
    ax.legend(loc="lower left", ncol=2)
    mu = float(cube["mu_t"].values)
    panel_label(ax, 0, rf"lines: sym P1 only (open: other states), $\mu = {fmt(mu)}$")
    ax = axes[0, 1]
    _amplitude_curves(ax, zoom, "A", symmetric_p1_only=False, label_fmt=r"$A = {}$")
    ax.set_xlabel(LABELS["B"])
    ax.set_ylabel(LABELS["amplitude"])
    ax.legend(loc="best", title="solid: B increasing\ndashed: B decreasing")
    panel_label(ax, 1, "near the first resonance")
    point = zoom.sel(A=snapshot_A, B=snapshot_B, method="nearest")
    branches = branch_names(point)
    amplitudes = [float(by_branch(point, b)["amplitude"].values) for b in branches]
    order = np.argsort(amplitudes)
    names = ["lower", "upper"]
    for k in range(2):
        sax = axes[1, k]
        sax.set_xlabel(LABELS["x"])
        sax.set_ylabel(LABELS["y"])
        if k >= len(branches):
            no_data(sax, "no second branch")
            panel_label(sax, 2 + k, f"{names[k]} branch")
            continue
        branch = branches[order[k] if len(branches) > 1 else 0]
        sub = by_branch(point, branch)
        draw_shapes(sax, sub["shape_x"].values, sub["shape_y"].values)
        panel_label(
            sax,
            2 + k,
            rf"{names[k]} branch ({branch}), $A = {fmt(float(sub['A'].values))}$, "
            rf"$B = {fmt(float(sub['B'].values))}$",
        )
    return fig
