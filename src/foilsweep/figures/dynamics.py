"""fig:bandstaircase (issue 13, item 6): the A = 0.3, mu = 1 band classified along B, and the class markers
other figures overlay. The numbers come from :func:`foilsweep.analysis.dynamics.band_staircase`; these
functions only draw."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from foilsweep.analysis import paper
from foilsweep.analysis.dynamics import band_staircase

from ._common import FAILED_COLOR, LABELS, fmt, new_figure, only, panel_label, state_label, styled

#: one marker per state class (foilsweep.dynamics.DYNAMICS_CLASSES), the same wherever classes are drawn
CLASS_STYLE = {
    "periodic": dict(marker="o", color="k", markerfacecolor="k"),
    "quasiperiodic": dict(marker="^", color="C0", markerfacecolor="C0"),
    "chaotic": dict(marker="x", color="C3", markerfacecolor="C3"),
    "unsettled": dict(marker="d", color="C1", markerfacecolor="none"),
    "failed": dict(marker="$?$", color=FAILED_COLOR, markerfacecolor=FAILED_COLOR),
}
CLASS_ORDER = ("periodic", "quasiperiodic", "chaotic", "unsettled", "failed")
CROSSING_STYLE = {
    "fold": dict(color="C2", linestyle="--"),
    "period_doubling": dict(color="C4", linestyle="-."),
    "torus": dict(color="C0", linestyle=":"),
    "unit_circle": dict(color="0.5", linestyle=":"),
}


def draw_class_rows(ax, band: dict, top: float = 0.97, step: float = 0.04, size: float = 2.5) -> list[str]:
    """One row per class present (axes heights top, top - step, ...), one marker per band point of that
    class at its B, the class named at the row's left: on a B axis a few times wider than the band, rows
    keep the classes apart where one strip would hide all but the last drawn. Returns the rows' classes."""
    transform = ax.get_xaxis_transform()
    rows = [name for name in CLASS_ORDER if (band["dynamics"] == name).any()]
    left = float(np.min(band["B"])) if band["B"].size else 0.0
    for k, name in enumerate(rows):
        y = top - k * step
        mask = band["dynamics"] == name
        ax.plot(
            band["B"][mask],
            np.full(int(mask.sum()), y),
            linestyle="none",
            markersize=size,
            transform=transform,
            clip_on=False,
            **CLASS_STYLE[name],
        )
        ax.text(left, y, f"{name} ", transform=transform, fontsize=5, ha="right", va="center")
    return rows


def _paper_marks(axes, band: dict) -> None:
    """The paper's states (fig:periodorbit, fig:FreqMu1A0.3) as grey verticals, named in the class panel."""
    lo, hi = (band["B"].min(), band["B"].max()) if band["B"].size else (np.nan, np.nan)
    for b, (period, symmetric) in sorted(paper.ORBIT_STATES.items()):
        if not (lo - 1e-12 <= b <= hi + 1e-12):
            continue
        for ax in axes:
            ax.axvline(b, color="0.75", linewidth=0.6, zorder=0)
        axes[-1].text(
            b,
            0.98,
            "paper: " + state_label(period, symmetric),
            transform=axes[-1].get_xaxis_transform(),
            rotation=90,
            fontsize=5.5,
            ha="right",
            va="top",
            color="0.35",
        )


@styled
def plot_bandstaircase(cube: xr.Dataset, fine_cube: xr.Dataset | None = None) -> Figure:
    """fig:bandstaircase: (a) the largest Lyapunov exponent lambda_1 vs B (non-periodic points with their
    3-sigma + ln(P)/P band around 0 shaded; periodic points ln|rho_1| / N from their Floquet multiplier);
    (b) the rotation number vs B with the locking windows (plateaus at p/q) and where our rotation number
    passes the paper's period-N states as p/N; (c) the state class vs B with the multiplier crossings.
    Grey verticals: the B where the paper reports its states (named in (c)).

    With ``fine_cube`` (the same protocol on a finer stretch, e.g. band_staircase_fine), its points are drawn
    small on the same axes (the class's markers; in (b) its windows as purple bars), and counted in the title.
    """
    cube = only(cube, keep=("B",))
    band = band_staircase(cube)
    B = band["B"]
    fig, axes = new_figure(3, 1, (7.2, 7.4), sharex=True)
    ax_l, ax_r, ax_c = axes[:, 0]
    nonp = np.isin(band["dynamics"], ("quasiperiodic", "chaotic", "unsettled"))
    if nonp.any():
        order = np.argsort(B)
        band_w = np.where(nonp, band["zero_band"], np.nan)[order]
        ax_l.fill_between(B[order], -band_w, band_w, color="0.88", linewidth=0, label="zero band")
    for name in ("quasiperiodic", "chaotic", "unsettled"):
        m = band["dynamics"] == name
        if m.any():
            style = dict(CLASS_STYLE[name])
            ax_l.errorbar(
                B[m],
                band["lyapunov"][m],
                yerr=band["lyapunov_error"][m],
                linestyle="none",
                markersize=3,
                elinewidth=0.6,
                label=name,
                **style,
            )
    per = band["dynamics"] == "periodic"
    if per.any():
        ax_l.plot(
            B[per],
            band["floquet_exponent"][per],
            linestyle="none",
            markersize=3,
            marker="o",
            color="k",
            markerfacecolor="none",
            label=r"periodic: $\ln|\rho_1|/N$",
        )
    ax_l.axhline(0.0, color="0.5", linewidth=0.5)
    ax_l.set_ylabel(r"$\lambda_1$ (per heave period)")
    ax_l.legend(loc="upper right", fontsize=6, ncols=2)
    P = band["lyapunov_periods"]
    panel_label(ax_l, 0, rf"largest Lyapunov exponent ($\pm 1\sigma$; over {P} periods)" if P else None)

    for name in CLASS_ORDER:
        m = band["dynamics"] == name
        if m.any():
            ax_r.errorbar(
                B[m],
                band["rotation_number"][m],
                yerr=band["rotation_error"][m],
                linestyle="none",
                markersize=3,
                elinewidth=0.6,
                **CLASS_STYLE[name],
            )
    for w in band["windows"]:
        if w["q"] == 1:
            continue
        ax_r.plot([w["lower"], w["upper"]], [w["rotation"]] * 2, color="C2", linewidth=2.5, alpha=0.6)
        ax_r.annotate(
            f"{w['p']}/{w['q']}",
            (w["upper"], w["rotation"]),
            xytext=(3, 2),
            textcoords="offset points",
            fontsize=5.5,
            color="C2",
        )
    placed = [s for s in band["paper_states"] if s["rotation_crossing"]]
    for s in placed:
        c = s["rotation_crossing"]
        ax_r.plot(c["B"], c["p"] / c["q"], marker="*", color="C4", markersize=7, linestyle="none")
        ax_r.annotate(
            f"{c['p']}/{c['q']}",
            (c["B"], c["p"] / c["q"]),
            xytext=(3, -7),
            textcoords="offset points",
            fontsize=5.5,
            color="C4",
        )
    handles = [Line2D([], [], color="C2", linewidth=2.5, alpha=0.6, label="locking window p/q")]
    if placed:
        handles.append(
            Line2D([], [], marker="*", color="C4", linestyle="none", label="ours = p/N of the paper's P$N$")
        )
    ax_r.legend(handles=handles, loc="upper right", fontsize=6)
    ax_r.set_ylim(-0.03, 1.03)
    ax_r.set_ylabel(r"rotation number (turns / period)")
    panel_label(ax_r, 1, "rotation number (periodic: exactly p/N)")

    codes = {name: k for k, name in enumerate(CLASS_ORDER)}
    for name in CLASS_ORDER:
        m = band["dynamics"] == name
        if m.any():
            ax_c.plot(
                B[m], np.full(int(m.sum()), codes[name]), linestyle="none", markersize=4, **CLASS_STYLE[name]
            )
    for k in np.flatnonzero(per & (band["period"] > 1)):
        if k > 0 and band["period"][k - 1] == band["period"][k]:
            continue  # one label per run of the same period
        ax_c.annotate(
            f"P{band['period'][k]}",
            (B[k], codes["periodic"]),
            xytext=(0, 5),
            textcoords="offset points",
            fontsize=5,
            ha="center",
        )
    kinds = set()
    for c in band["crossings"]:
        ax_c.axvline(c["value"], linewidth=0.9, **CROSSING_STYLE[c["kind"]])
        kinds.add(c["kind"])
    ax_c.set_yticks(range(len(CLASS_ORDER)), CLASS_ORDER, fontsize=7)
    ax_c.set_ylim(-0.6, len(CLASS_ORDER) - 0.4)
    ax_c.set_ylabel("state class")
    for ax in (ax_l, ax_r, ax_c):
        ax.set_xlabel(LABELS["B"])
    if kinds:
        ax_c.legend(
            handles=[
                Line2D([], [], linewidth=0.9, label=k.replace("_", " "), **CROSSING_STYLE[k])
                for k in sorted(kinds)
            ],
            loc="center right",
            fontsize=6,
            title=r"$|\rho_1| = 1$",
            title_fontsize=6,
        )
    panel_label(ax_c, 2, "state class (foilsweep.dynamics.classify)")
    fine_note = ""
    if fine_cube is not None:
        fine = band_staircase(only(fine_cube, keep=("B",)))
        for name in CLASS_ORDER:
            m = fine["dynamics"] == name
            if not m.any():
                continue
            small = dict(linestyle="none", markersize=1.6, alpha=0.8, **CLASS_STYLE[name])
            y = np.where(name == "periodic", fine["floquet_exponent"], fine["lyapunov"])[m]
            ax_l.plot(fine["B"][m], y, **small)
            ax_r.plot(fine["B"][m], fine["rotation_number"][m], **small)
            ax_c.plot(fine["B"][m], np.full(int(m.sum()), codes[name] - 0.25), **small)
        for w in fine["windows"]:
            if w["q"] > 1:
                ax_r.plot([w["lower"], w["upper"]], [w["rotation"]] * 2, color="C4", linewidth=1.2, alpha=0.8)
        lo, hi = (fine["B"].min(), fine["B"].max()) if fine["B"].size else (np.nan, np.nan)
        fine_note = (
            f"\n+ {fine['total']} points at $\\Delta B = {fine['spacing']:.2g}$ in [{lo:.3g}, {hi:.3g}]"
            " (small markers; in (c) below each row)"
        )
    _paper_marks(axes[:, 0], band)
    A = float(np.asarray(cube["A"].values).ravel()[0]) if "A" in cube.coords else float("nan")
    mu = float(np.asarray(cube["mu_t"].values).ravel()[0]) if "mu_t" in cube.coords else float("nan")
    fig.suptitle(
        rf"Band staircase, $A = {fmt(A)}$, $\mu = {fmt(mu)}$, $\Delta B = {band['spacing']:.2g}$,"
        f" {band['total']} points ({band['failed_points']} failed){fine_note}",
        fontsize=9,
    )
    return fig
