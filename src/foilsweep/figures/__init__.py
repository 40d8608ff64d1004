"""The paper's figures and ours beyond it: one plotting function per figure label, each returning a
matplotlib Figure.

``FIGURES`` maps every label of FIGURES.md (without ``fig:``) to its function; the workflow's figure rule
looks the function up here. All figures share ``foilsweep.mplstyle``. The numbers behind them (scaling and
boundary-layer fits, tip series) are computed in :mod:`foilsweep.analysis.cubes`; their names are
re-exported here.
"""

from __future__ import annotations

from foilsweep.analysis.cubes import (
    boundary_layer_curves,
    boundary_layer_fits,
    linear_solution,
    scaling_fits,
    tip_series,
)

from ._common import PAPER_MARKERS, paper_style, state_label, state_style, style_path
from .dynamics import plot_bandstaircase
from .edges import plot_pinnedresonance, plot_pinnedscaling, plot_pitchmap
from .fixed import (
    plot_FreqMu1A03,
    plot_periodiag,
    plot_periodiagA,
    plot_periodorbit,
    plot_resonanceA,
    plot_resonancemu,
)
from .free import (
    plot_boundarylayer,
    plot_mutscaling,
    plot_SwimBvsA,
    plot_SwimBvsMut,
    plot_SwimMode,
    plot_SwimModeA,
)
from .linear_comparison import plot_lincomp, plot_lmcompA

FIGURES = {
    "lincomp": plot_lincomp,
    "lmcompA": plot_lmcompA,
    "periodiag": plot_periodiag,
    "FreqMu1A0.3": plot_FreqMu1A03,
    "periodorbit": plot_periodorbit,
    "periodiagA": plot_periodiagA,
    "resonancemu": plot_resonancemu,
    "resonanceA": plot_resonanceA,
    "SwimBvsMut": plot_SwimBvsMut,
    "SwimMode": plot_SwimMode,
    "mutscaling": plot_mutscaling,
    "boundarylayer": plot_boundarylayer,
    "SwimBvsA": plot_SwimBvsA,
    "SwimModeA": plot_SwimModeA,
    # beyond the paper (issue 12)
    "pinnedscaling": plot_pinnedscaling,
    "pitchmap": plot_pitchmap,
    "pinnedresonance": plot_pinnedresonance,
    # beyond the paper (issue 13): the A = 0.3, mu = 1 band classified along B
    "bandstaircase": plot_bandstaircase,
}


def save(fig, stem: str) -> list[str]:
    """Write ``stem``.pdf and ``stem``.png (the shared style's dpi); returns the paths written."""
    paths = []
    with paper_style():
        for ext in ("pdf", "png"):
            path = f"{stem}.{ext}"
            fig.savefig(path)
            paths.append(path)
    return paths


__all__ = [
    "FIGURES",
    "PAPER_MARKERS",
    "paper_style",
    "style_path",
    "state_label",
    "state_style",
    "save",
    "scaling_fits",
    "boundary_layer_curves",
    "boundary_layer_fits",
    "linear_solution",
    "tip_series",
    *[f.__name__ for f in FIGURES.values()],
]
