"""Shared pieces of the figure functions: the style, the paper's state markers, drawing helpers.

The cube helpers (converged, only, values, fmt, branch_names, by_branch, state_label) live in
:mod:`foilsweep.analysis.cubes` and are re-exported here for the figure modules and older scripts.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from contextlib import contextmanager
from importlib import resources

import matplotlib

matplotlib.use("Agg", force=False)

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

from foilsweep.analysis.cubes import (  # noqa: E402, F401  (re-exported: the figures' and old scripts' names)
    PARAMETER_DIMS,
    branch_names,
    by_branch,
    converged,
    fmt,
    only,
    state_label,
    values,
)

# Axis labels in the paper's symbols.
LABELS = {
    "A": r"$A$",
    "B": r"$B$",
    "mu": r"$\mu$",
    "mu_t": r"$\mu_t$",
    "mu_f": r"$\mu_f$",
    "amplitude": r"$A_v$",
    "speed": r"$-\bar{u}$",
    "power": r"$\bar{P}$",
    "t": r"$t$",
    "x": r"$x$",
    "y": r"$y$",
    "y_t": r"$\partial_t y$",
    "frequency": r"frequency $f$",
    "spectrum": r"$|\hat{f}|$",
}

SYMMETRIC_COLOR = "k"
ASYMMETRIC_COLOR = "#C0392B"
NONPERIODIC_COLOR = "0.45"
FAILED_COLOR = "0.7"
ASTERISK = (6, 2, 0)  # six-armed asterisk, the caption's \ast

# (period, symmetric) -> (marker, filled) exactly as the captions of fig:periodiag and fig:periodiagA
# (where the two captions disagree on the symmetry of x and <, fig:periodiag's reading is kept; the other
# symmetry of the same period then gets the same glyph in the other colour, see state_style).
PAPER_MARKERS: dict[tuple[int, bool], tuple[object, bool]] = {
    (1, True): ("+", False),
    (1, False): (">", False),
    (3, True): ("x", False),
    (5, False): ("s", False),
    (6, True): ("^", False),
    (7, True): ("*", False),
    (9, True): ("v", False),
    (10, False): ("<", False),
    (13, False): ("D", False),
    (15, True): (ASTERISK, False),
    (17, True): ("o", True),
}

# The legend entries each periodicity diagram's caption lists, in the caption's order.
PERIODIAG_STATES = [
    (0, None),
    (1, True),
    (1, False),
    (3, True),
    (5, False),
    (6, True),
    (9, True),
    (10, False),
    (13, False),
]
PERIODIAGA_STATES = [
    (0, None),
    (1, True),
    (1, False),
    (3, True),
    (7, True),
    (9, True),
    (10, False),
    (15, True),
    (17, True),
]


def style_path() -> str:
    """Path of the shared matplotlib style file shipped with the package."""
    return str(resources.files("foilsweep.figures") / "foilsweep.mplstyle")


@contextmanager
def paper_style():
    """Context in which every figure is drawn: the shared style file."""
    with plt.style.context(style_path()):
        yield


def styled(function):
    """Decorator: draw the whole figure inside the shared style (rcParams are read when artists are made)."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with paper_style():
            return function(*args, **kwargs)

    return wrapper


def new_figure(nrows: int, ncols: int, figsize: tuple[float, float], **kwargs) -> tuple[Figure, np.ndarray]:
    """A Figure (not attached to pyplot's global state) and a 2-D array of its axes."""
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kwargs)
    return fig, axes


def panel_label(ax, index: int, text: str | None = None) -> None:
    """Paper-style panel tag "(a)", "(b)", ... in the top-left corner, with an optional title."""
    tag = f"({chr(ord('a') + index)})"
    ax.set_title(f"{tag} {text}" if text else tag, loc="left", fontsize=9)


def state_style(period: int, symmetric: bool | None) -> dict:
    """Marker keywords (marker, colours, label) for a (period, symmetric) state; every pair gets one.

    Non-periodic is an open circle. Listed pairs use the paper's glyph; the other symmetry of a listed period
    uses the same glyph in the other colour; any other period falls back to its number as a text marker.
    """
    label = state_label(period, symmetric)
    if period is None or period <= 0:
        return dict(
            marker="o",
            markerfacecolor="none",
            markeredgecolor=NONPERIODIC_COLOR,
            color=NONPERIODIC_COLOR,
            label=label,
        )
    period = int(period)
    symmetric = bool(symmetric)
    color = SYMMETRIC_COLOR if symmetric else ASYMMETRIC_COLOR
    if (period, symmetric) in PAPER_MARKERS:
        marker, filled = PAPER_MARKERS[(period, symmetric)]
    elif (period, not symmetric) in PAPER_MARKERS:
        marker, filled = PAPER_MARKERS[(period, not symmetric)]
    else:
        marker, filled = rf"$\mathregular{{{period}}}$", True
    face = color if filled else "none"
    return dict(marker=marker, markerfacecolor=face, markeredgecolor=color, color=color, label=label)


FAILED_STYLE = dict(
    marker="$?$",
    markerfacecolor=FAILED_COLOR,
    markeredgecolor=FAILED_COLOR,
    color=FAILED_COLOR,
    label="failed",
)


def state_handles(states: Iterable[tuple[int, bool | None]], failed: bool = False) -> list[Line2D]:
    """Legend handles for the given states (in order, without duplicates), optionally with "failed"."""
    seen: list[str] = []
    handles = []
    for period, symmetric in states:
        style = state_style(period, symmetric)
        if style["label"] in seen:
            continue
        seen.append(style["label"])
        handles.append(Line2D([], [], linestyle="none", markersize=6, **style))
    if failed:
        handles.append(Line2D([], [], linestyle="none", markersize=6, **FAILED_STYLE))
    return handles


BRANCH_LINESTYLE = {None: "-", "forward": "-", "backward": "--"}


def draw_shapes(
    ax,
    shape_x: np.ndarray,
    shape_y: np.ndarray,
    *,
    dx: float = 0.0,
    dy: float = 0.0,
    leading_edge: bool = False,
    recentre: float | None = None,
    color: str = "k",
) -> None:
    """Draw one period of foil shapes (phase, s) as thin lines, optionally the leading-edge path and a copy
    re-centred on the leading edge at horizontal offset ``recentre``."""
    n_phase = shape_x.shape[0]
    shades = np.linspace(0.25, 1.0, n_phase)
    for k in range(n_phase):
        ax.plot(shape_x[k] + dx, shape_y[k] + dy, color=color, alpha=float(shades[k]), linewidth=0.6)
    if leading_edge:
        ax.plot(shape_x[:, 0] + dx, shape_y[:, 0] + dy, color=ASYMMETRIC_COLOR, linewidth=1.2)
    if recentre is not None:
        centred = shape_x - shape_x[:, :1]
        for k in range(n_phase):
            ax.plot(
                centred[k] + recentre, shape_y[k] + dy, color=color, alpha=float(shades[k]), linewidth=0.6
            )
    ax.set_aspect("equal", adjustable="datalim")


def no_data(ax, text: str = "no points") -> None:
    """Mark an empty panel instead of leaving it blank."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.5")


def log_axes(ax, x: bool = False, y: bool = False) -> None:
    """Log-scale the requested axes only where the panel has positive finite data to show (an empty or
    all-masked panel, e.g. no symmetric period-1 point in a tiny run, stays linear instead of failing)."""
    xs, ys = [], []
    for line in ax.get_lines():
        xd = np.asarray(line.get_xdata(), dtype=float)
        yd = np.asarray(line.get_ydata(), dtype=float)
        good = np.isfinite(xd) & np.isfinite(yd)
        xs.append(xd[good])
        ys.append(yd[good])
    xs = np.concatenate(xs) if xs else np.array([])
    ys = np.concatenate(ys) if ys else np.array([])
    if x and np.any(xs > 0):
        ax.set_xscale("log")
        _plain_log_labels(ax.xaxis)
    if y and np.any(ys > 0):
        ax.set_yscale("log")
        _plain_log_labels(ax.yaxis)


def _plain_log_labels(axis) -> None:
    """Major ticks of a log axis labelled as plain numbers (0.1, 1, 10), minor ticks unlabelled: the
    default mathtext labels of minor ticks overlap on short axes."""
    low, high = sorted(axis.get_view_interval())
    decades = np.log10(high / low) if low > 0 else np.inf
    if decades < 3:  # short ranges: label 1, 2, 5 of each decade, else only powers of ten are labelled
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def linear_reference(ax, B, response, resonances, points: int = 600) -> None:
    """The frictionless linear response ``response(B_values)`` dashed over the panel's B range, and the
    linear resonances ``resonances`` inside it as faint verticals (fig:resonancemu, pinnedresonance)."""
    B = np.asarray(B, dtype=float)
    curve_B = np.geomspace(B.min(), B.max(), points)
    ax.plot(curve_B, response(curve_B), "--", color="0.4", linewidth=0.8, label=r"linear, $\mu = 0$")
    for b in resonances:
        if B.min() <= b <= B.max():
            ax.axvline(b, color="0.8", linewidth=0.6, zorder=0)
