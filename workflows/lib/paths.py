"""Every file name of the workflow in one place (the showyourwork habit): rules and scripts import it."""

from __future__ import annotations

RESULTS = "results"
SWEEP_SOURCES = "config/sweeps"


def set_results(root: str) -> None:
    """Where this run writes (config key ``results``): ``results`` for the quick and ci profiles,
    ``results/paper`` for the committed paper-resolution gallery. Every name below is under it."""
    global RESULTS, REPORT, PROVENANCE
    RESULTS = root.rstrip("/") or "."
    REPORT = f"{RESULTS}/report.md"
    PROVENANCE = f"{RESULTS}/provenance.json"


def sweep_source(sweep: str) -> str:
    """The sweep's own YAML (paper resolution), before the profile's overrides."""
    return f"{SWEEP_SOURCES}/{sweep}.yaml"


def sweep_config(sweep: str) -> str:
    """The effective sweep YAML the cube is built from: source + profile defaults + profile overrides."""
    return f"{RESULTS}/configs/{sweep}.yaml"


def cube(sweep: str) -> str:
    return f"{RESULTS}/cubes/{sweep}.zarr"


def partial_cubes() -> str:
    """Where unfinished cubes live (outside snakemake's outputs, so an interrupted sweep resumes)."""
    return f"{RESULTS}/cubes/.partial"


def fit(name: str) -> str:
    return f"{RESULTS}/fits/{name}.json"


def figure(label: str, ext: str) -> str:
    return f"{RESULTS}/figures/{label}.{ext}"


def log(rule: str, name: str) -> str:
    return f"{RESULTS}/logs/{rule}/{name}.log"


def benchmark(rule: str, name: str) -> str:
    """snakemake's per-job timing (wall s, max RSS, CPU s) of one job, read back by the report."""
    return f"{RESULTS}/benchmarks/{rule}/{name}.tsv"


set_results(RESULTS)
CLAIMS = "workflows/report/claims.yaml"
FIGURE_EXTENSIONS = ("pdf", "png")

# Figure label (FIGURES.md, without "fig:") -> keyword of its plotting function -> cube (or list of cubes).
FIGURE_INPUTS: dict[str, dict[str, str | list[str]]] = {
    "lincomp": {"source": "lincomp"},
    "lmcompA": {"sources": "lmcompA"},
    "periodiag": {"cube": "periodiag", "band_cube": "band_staircase"},
    "FreqMu1A0.3": {"cube": "bifurcation_mu1", "band_cube": "band_staircase"},
    "periodorbit": {"cube": "periodorbit"},
    "periodiagA": {"cube": "periodiagA"},
    "resonancemu": {"cube": "resonance_mu", "modes_cube": "resonance_modes"},
    "resonanceA": {"cube": "resonance_A", "zoom_cube": "resonance_A_zoom"},
    "SwimBvsMut": {"cube": "swim_mu_t"},
    "SwimMode": {"cube": "swim_modes"},
    "mutscaling": {"cube": "mut_scaling", "short_cube": "mut_scaling_short"},
    "boundarylayer": {"cube": "boundary_layer"},
    "SwimBvsA": {"cube": "swim_A"},
    "SwimModeA": {"cube": "swim_modes_A"},
    # beyond the paper (issue 12): the leading edge
    "pinnedscaling": {
        "cube": "clamped_scaling",
        "pinned_cube": "pinned_scaling",
        "short_cube": "clamped_scaling_short",
        "pinned_short_cube": "pinned_scaling_short",
        "layer_cube": "pinned_layer",
    },
    "pitchmap": {"cube": "pitch_map"},
    "pinnedresonance": {"cube": "pinned_resonance"},
    # beyond the paper (issue 13): the A = 0.3, mu = 1 band classified along B
    "bandstaircase": {"cube": "band_staircase", "fine_cube": "band_staircase_fine"},
}

# The code behind each figure, as paths inside the foilsweep package: the figure rule's code inputs, so
# editing one figure's module redraws only the figures drawn there. FIGURE_CODE holds the module of each
# label's plotting function; SHARED_FIGURE_CODE what every figure uses (the registry, the drawing helpers,
# the style, and the analysis of cubes, with the paper's values). tests/test_workflow.py checks that every
# plotting function, and every figures module it draws with, is among its label's inputs.
SHARED_FIGURE_CODE = (
    "figures/__init__.py",
    "figures/_common.py",
    "figures/foilsweep.mplstyle",
    "analysis/cubes.py",
    "analysis/derived.py",
    "analysis/paper.py",
)
FIGURE_CODE: dict[str, tuple[str, ...]] = {
    "lincomp": ("figures/linear_comparison.py",),
    "lmcompA": ("figures/linear_comparison.py",),
    "periodiag": ("figures/fixed.py", "figures/dynamics.py", "analysis/dynamics.py"),
    "FreqMu1A0.3": ("figures/fixed.py", "figures/dynamics.py", "analysis/dynamics.py"),
    "periodorbit": ("figures/fixed.py",),
    "periodiagA": ("figures/fixed.py",),
    "resonancemu": ("figures/fixed.py",),
    "resonanceA": ("figures/fixed.py",),
    "SwimBvsMut": ("figures/free.py",),
    "SwimMode": ("figures/free.py",),
    "mutscaling": ("figures/free.py",),
    "boundarylayer": ("figures/free.py",),
    "SwimBvsA": ("figures/free.py",),
    "SwimModeA": ("figures/free.py",),
    "pinnedscaling": ("figures/edges.py", "figures/free.py", "analysis/edges.py"),
    "pitchmap": ("figures/edges.py", "figures/free.py", "analysis/edges.py"),
    "pinnedresonance": ("figures/edges.py", "figures/free.py", "analysis/edges.py"),
    "bandstaircase": ("figures/dynamics.py", "analysis/dynamics.py"),
}
# The code behind every fit (workflows/scripts/fit.py reads cubes only through these; it imports nothing
# from foilsweep.figures).
FIT_CODE = (
    "analysis/cubes.py",
    "analysis/derived.py",
    "analysis/paper.py",
    "analysis/edges.py",
    "analysis/dynamics.py",
)


def figure_code(label: str) -> list[str]:
    """A figure's code inputs inside the package: its own module(s) and the shared ones."""
    return list(FIGURE_CODE[label]) + list(SHARED_FIGURE_CODE)


# Fit name -> keyword -> cube. Each fit writes fit(name) with the numbers the report compares to the paper.
FIT_INPUTS: dict[str, dict[str, str]] = {
    "lincomp": {"cube": "lincomp"},
    "periodorbit": {"cube": "periodorbit"},
    "resonance": {"cube": "resonance_mu"},
    "bistability": {"cube": "resonance_A_zoom"},
    "swimming": {"cube": "swim_mu_t"},
    "scaling": {"cube": "mut_scaling", "short": "mut_scaling_short"},
    "boundary_layer": {"cube": "boundary_layer"},
    "leading_edge": {
        "cube": "clamped_scaling",
        "pinned": "pinned_scaling",
        "short": "clamped_scaling_short",
        "pinned_short": "pinned_scaling_short",
        "layer": "pinned_layer",
        "pitch": "pitch_map",
        "resonance": "pinned_resonance",
    },
    # issue 13, item 6: the A = 0.3, mu = 1 band classified along B
    "band": {"cube": "band_staircase"},
    # the same on the locking stretch 0.355-0.385 at 4x the resolution (the windows' edges)
    "band_fine": {"cube": "band_staircase_fine"},
}


def figure_cubes(label: str) -> list[str]:
    """The cubes a figure reads, flattened."""
    out: list[str] = []
    for value in FIGURE_INPUTS[label].values():
        out += [value] if isinstance(value, str) else list(value)
    return out


def all_sweeps() -> list[str]:
    """Every cube behind the figures and fits (each has config/sweeps/<name>.yaml)."""
    names = {c for label in FIGURE_INPUTS for c in figure_cubes(label)}
    names |= {c for inputs in FIT_INPUTS.values() for c in inputs.values()}
    return sorted(names)
