"""Tests of foilsweep.figures on small synthetic cubes shaped like the sweep's (no solver needed)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

from foilsweep import figures
from foilsweep.figures import derived
from foilsweep.figures._common import PERIODIAG_STATES, PERIODIAGA_STATES, state_label, state_style
from synthetic import band_cube

# A cycle of states covering every marker of both captions, a fallback period and non-periodic.
STATES = [
    (1, True),
    (1, False),
    (3, True),
    (5, False),
    (6, True),
    (9, True),
    (10, False),
    (13, False),
    (7, True),
    (15, True),
    (17, True),
    (0, False),
    (4, True),
    (3, False),
]


def make_cube(
    A,
    B,
    mu_t,
    mu_f="same",
    base="fixed",
    branch=False,
    n=16,
    phases=8,
    window=6,
    per_period=10,
    f_max=4.0,
    failed=(),
    initial="rest",
    periods=12,
    seed=0,
) -> xr.Dataset:
    """A cube with the sweep's dims and per-point variables, filled with plausible synthetic values."""
    rng = np.random.default_rng(seed)
    axes = {
        "A": np.atleast_1d(np.asarray(A, float)),
        "B": np.atleast_1d(np.asarray(B, float)),
        "mu_t": np.atleast_1d(np.asarray(mu_t, float)),
    }
    if mu_f != "same":
        axes["mu_f"] = np.atleast_1d(np.asarray(mu_f, float))
    dims = list(axes)
    coords = dict(axes)
    if branch:
        dims.append("branch")
        coords["branch"] = ["forward", "backward"]
    shape = tuple(len(coords[d]) for d in dims)
    grid = np.meshgrid(
        *[np.asarray(coords[d]) if d != "branch" else np.arange(2) for d in dims], indexing="ij"
    )
    P = dict(zip(dims, grid, strict=True))
    a, b, mt = P["A"], P["B"], P["mu_t"]
    npts = int(np.prod(shape))
    period = np.array([STATES[k % len(STATES)][0] for k in range(npts)], dtype="int16").reshape(shape)
    symmetric = np.array([STATES[k % len(STATES)][1] for k in range(npts)]).reshape(shape)
    status = np.ones(shape, dtype="int8")
    for index in failed:
        status[index] = 2
    resonance = 1 / (np.abs(np.log(b / 3.2)) + 0.2) + 0.5 / (np.abs(np.log(b / 0.08)) + 0.3)
    amplitude = a * resonance / (1 + mt)
    if branch:
        amplitude = amplitude * (1 + 0.3 * P["branch"])
    speed = 0.1 * mt**0.25 * a / 0.1 * (1 - np.exp(-b))
    power = mt ** (5 / 12) * (1 + 0.1 * np.log1p(b))
    wp = np.arange(1, window + 1)
    positive = amplitude[..., None] * (1 + 0.05 * rng.standard_normal(shape + (window,)))
    frequency = np.arange(int(f_max * window) + 1) / window
    spectrum = amplitude[..., None] * np.exp(-((frequency - 1.0) ** 2) / 0.02) + 1e-4
    s = np.arange(n + 1) / n
    ph = np.arange(phases) / phases
    wave = np.sin(2 * np.pi * (ph[:, None] - 0.5 * s[None, :]))
    shape_y = (a[..., None, None] * wave) * (1 + s[None, :] ** 2)
    shape_x = np.broadcast_to(s, shape + (phases, n + 1)).copy()
    if base == "free":
        shape_x = shape_x - 0.05 * ph[:, None]
    sample = (np.arange(window * per_period) + 1) / per_period
    tip_y = amplitude[..., None] * np.sin(2 * np.pi * sample)
    tip_y_t = 2 * np.pi * amplitude[..., None] * np.cos(2 * np.pi * sample)
    data = {
        "status": (
            dims,
            status,
            {
                "long_name": "point status",
                "units": "1",
                "flag_values": [0, 1, 2],
                "flag_meanings": "pending converged failed",
            },
        ),
        "amplitude": (dims, amplitude),
        "amplitude_positive": (dims + ["window_period"], positive),
        "amplitude_negative": (dims + ["window_period"], -positive),
        "period": (dims, period),
        "symmetric": (dims, symmetric),
        "speed": (dims, speed if base == "free" else np.full(shape, np.nan)),
        "speed_drift": (dims, np.zeros(shape)),
        "mean_power": (dims, power),
        "power_drift": (dims, np.zeros(shape)),
        "spectrum": (dims + ["frequency"], spectrum),
        "shape_x": (dims + ["phase", "s"], shape_x),
        "shape_y": (dims + ["phase", "s"], shape_y),
        "tip_y": (dims + ["sample"], tip_y),
        "tip_y_t": (dims + ["sample"], tip_y_t),
    }
    coords.update(window_period=wp, frequency=frequency, phase=ph, s=s, sample=sample)
    cube = xr.Dataset(data, coords=coords)
    if mu_f == "same":
        cube = cube.assign_coords(mu_f=("mu_t", axes["mu_t"]))
    cube.attrs.update(base=base, periods=periods, window=window, initial=initial)
    return cube


B_LOG = np.geomspace(0.01, 10, 14)


def cubes_for(label: str) -> dict:
    """Keyword arguments of each figure function, as the workflow passes them."""
    c = make_cube
    return {
        "lincomp": lambda: dict(source=c(0.01, 1.0, 0.0, initial="paper", periods=6, window=6)),
        "lmcompA": lambda: dict(sources=c([0.01, 0.05, 0.1], 1.0, 0.0, initial="periodic", periods=6)),
        "periodiag": lambda: dict(
            cube=c(0.3, [0.2, 0.3, 0.5, 1.0], [0.1, 0.5, 1, 3, 10], failed=[(0, 0, 1)])
        ),
        "FreqMu1A0.3": lambda: dict(cube=c(0.3, np.linspace(0.2, 0.6, 9), 1.0)),
        "periodorbit": lambda: dict(
            cube=c(0.3, [0.6, 0.5, 0.48, 0.45, 0.4, 0.35, 0.33, 0.31, 0.3, 0.2], 1.0)
        ),
        "periodiagA": lambda: dict(cube=c([0.1, 0.2, 0.3, 0.5], 0.5, [0.1, 0.5, 2, 5, 20])),
        "resonancemu": lambda: dict(
            cube=c(0.05, B_LOG, [0.1, 0.5, 1.0]), modes_cube=c(0.05, [6, 1, 0.09, 0.02], 0.1)
        ),
        "resonanceA": lambda: dict(
            cube=c([0.03, 0.1, 0.3], B_LOG, 0.1, branch=True),
            zoom_cube=c([0.3, 0.5], np.linspace(2.6, 3.6, 6), 0.1, branch=True),
        ),
        "SwimBvsMut": lambda: dict(cube=c(0.1, B_LOG * 10, [0.3, 1, 10, 100], mu_f=[0.01], base="free")),
        "SwimMode": lambda: dict(cube=c(0.1, [0.5, 2.5, 10], [1, 10, 100], mu_f=[0.01], base="free")),
        "mutscaling": lambda: dict(
            cube=c(0.1, [1, 5, 10, 100], [1, 3, 10, 30, 100, 300], mu_f=[0.01], base="free", periods=30),
            short_cube=c(0.1, [1, 5, 10, 100], [1, 3, 10, 30, 100, 300], mu_f=[0.01], base="free"),
        ),
        "boundarylayer": lambda: dict(cube=c(0.1, 10.0, [10, 30, 100, 300], mu_f=[0.01], base="free", n=32)),
        "SwimBvsA": lambda: dict(cube=c([0.03, 0.1, 0.3], B_LOG * 10, [1, 100], mu_f=[0.01], base="free")),
        "SwimModeA": lambda: dict(cube=c(0.3, [1.8, 2.5], 1.0, mu_f=[0.01], base="free")),
        "pinnedscaling": lambda: dict(
            cube=c(0.1, [1, 10], [1, 10, 100, 1000, 10000], mu_f=[0.01], base="free"),
            pinned_cube=c(0.1, [1, 10], [1, 10, 100, 1000, 10000], mu_f=[0.01], base="free", seed=1),
            short_cube=c(0.1, [1, 10], [1, 10, 100, 1000], mu_f=[0.01], base="free", seed=2),
            pinned_short_cube=c(0.1, [1, 10], [1, 10, 100, 1000], mu_f=[0.01], base="free", seed=3),
            layer_cube=c(0.1, 10.0, [10, 100, 1000], mu_f=[0.01], base="free", n=32),
        ),
        "pitchmap": lambda: dict(cube=pitch_cube()),
        "pinnedresonance": lambda: dict(
            cube=c([0.01, 0.1], np.geomspace(0.002, 3.0, 20), 0.1, failed=[(1, 3, 0)])
        ),
        "bandstaircase": lambda: dict(cube=band_cube(), fine_cube=band_cube().sel(B=slice(0.36, 0.40))),
    }[label]()


def pitch_cube(pitch=(0.0, 0.1, 0.3, 0.6), phase=(-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi)) -> xr.Dataset:
    """A free-base cube with pitch and pitch_phase dims whose efficiency peaks at (0.3, -pi/2) by
    construction: speed 1 + 2 g, power 1 + g^2 with g a bump there (speed / power is largest at g = 1)."""
    base = make_cube(0.1, 10.0, [100.0, 1000.0], mu_f=[0.01], base="free")
    cube = base.expand_dims(pitch=np.asarray(pitch), pitch_phase=np.asarray(phase)).copy(deep=True)
    pp, ph = np.meshgrid(np.asarray(pitch), np.asarray(phase), indexing="ij")
    bump = np.exp(-(((pp - 0.3) / 0.15) ** 2) - ((np.angle(np.exp(1j * (ph + np.pi / 2)))) / 0.8) ** 2)
    g = xr.DataArray(bump, dims=("pitch", "pitch_phase"))
    cube["speed"] = (1 + 2 * g) * cube["mu_t"] ** 0.25
    cube["mean_power"] = (1 + g**2) * cube["mu_t"] ** (5 / 12)
    return cube.transpose("A", "B", "mu_t", "mu_f", "pitch", "pitch_phase", ...)


PANELS = {
    "lincomp": 2,
    "lmcompA": 1,
    "periodiag": 2,
    "FreqMu1A0.3": 2,
    "periodorbit": 20,
    "periodiagA": 2,
    "resonancemu": 5,
    "resonanceA": 4,
    "SwimBvsMut": 2,
    "SwimMode": 4,
    "mutscaling": 4,  # long run (a, b) and short run (c, d), side by side
    "boundarylayer": 3,
    "SwimBvsA": 4,
    "SwimModeA": 2,
    "pinnedscaling": 9,  # settled (a-c), short (d-f), the pinned layer (g-i)
    "pitchmap": 6,  # -u, P, -u / P for each of two mu_t
    "pinnedresonance": 1,
    "bandstaircase": 3,  # lambda_1, rotation number, class
}


def panels(fig: Figure) -> list:
    """The panel axes: those carrying a paper-style "(a)" tag (colourbars have none)."""
    return [ax for ax in fig.axes if ax.get_title(loc="left").startswith("(")]


def test_every_figure_of_the_paper_has_a_function():
    assert set(figures.FIGURES) == set(PANELS)


@pytest.mark.parametrize("label", sorted(PANELS))
def test_figure_panels_and_labels(label, tmp_path):
    fig = figures.FIGURES[label](**cubes_for(label))
    assert isinstance(fig, Figure)
    axes = panels(fig)
    assert len(axes) == PANELS[label]
    tags = [ax.get_title(loc="left").split()[0] for ax in axes]
    assert len(set(tags)) == len(tags), tags
    for ax in axes:
        if ax.has_data():
            assert ax.get_xlabel(), (label, ax.get_title(loc="left"))
            assert ax.get_ylabel(), (label, ax.get_title(loc="left"))
    written = figures.save(fig, str(tmp_path / label))
    for path in written:
        assert (tmp_path / path).stat().st_size > 1000


def _legend_texts(fig: Figure) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


@pytest.mark.parametrize(
    "label, states", [("periodiag", PERIODIAG_STATES), ("periodiagA", PERIODIAGA_STATES)]
)
def test_periodicity_diagram_has_the_caption_legend(label, states):
    fig = figures.FIGURES[label](**cubes_for(label))
    texts = _legend_texts(fig)
    for state in states:
        assert state_label(*state) in texts
    assert "failed" in texts if label == "periodiag" else True
    # states present beyond the caption (the fallback period 4) are added, not dropped
    assert "sym P4" in texts


def test_periodicity_diagram_draws_every_point_once():
    cube = cubes_for("periodiag")["cube"]
    fig = figures.plot_periodiag(cube)
    drawn = sum(len(line.get_xdata()) for ax in panels(fig) for line in ax.get_lines())
    assert drawn == cube.sizes["B"] * cube.sizes["mu_t"]


def test_every_state_gets_a_distinct_marker():
    seen = set()
    for period in range(0, 21):
        for symmetric in (True, False):
            style = state_style(period, symmetric)
            key = (str(style["marker"]), style["markeredgecolor"], style["markerfacecolor"])
            if period == 0:
                assert style["label"] == "non-periodic"
                continue
            assert key not in seen, (period, symmetric)
            seen.add(key)


def test_paper_markers_follow_the_captions():
    assert state_style(1, True)["marker"] == "+"
    assert state_style(1, False)["marker"] == ">"
    assert state_style(13, False)["marker"] == "D"
    assert state_style(0, None)["marker"] == "o" and state_style(0, None)["markerfacecolor"] == "none"
    assert state_style(17, True)["markerfacecolor"] != "none"  # the caption's filled bullet
    mirrored = state_style(3, False)
    assert mirrored["marker"] == "x" and mirrored["color"] != state_style(3, True)["color"]
    assert "4" in state_style(4, True)["marker"]  # fallback: the period number as the glyph


def test_mutscaling_without_a_short_cube_has_one_row():
    one_row = figures.FIGURES["mutscaling"](cube=cubes_for("mutscaling")["cube"])
    assert len(panels(one_row)) == 2


def test_figure_refuses_a_cube_with_an_unexpected_axis():
    cube = make_cube([0.1, 0.3], [1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="A"):
        figures.plot_FreqMu1A03(cube)


def test_resonanceA_snapshots_pick_lower_and_upper_branch():
    kwargs = cubes_for("resonanceA")
    fig = figures.plot_resonanceA(**kwargs)
    titles = [ax.get_title(loc="left") for ax in panels(fig)]
    assert "lower branch (forward)" in titles[2] and "upper branch (backward)" in titles[3]


def test_lincomp_matches_a_linear_cube():
    # a cube whose tip is the linear solution itself: the two curves of panel (a) coincide
    cube = make_cube(0.01, 1.0, 0.0, initial="paper", periods=6, window=6, per_period=20)
    run = figures.tip_series(cube)[0]
    exact = figures.linear_solution(0.01, 1.0, "paper").tip(run["t"])
    cube["tip_y"].values[...] = exact.reshape(cube["tip_y"].shape)
    fig = figures.plot_lincomp(cube)
    lines = panels(fig)[0].get_lines()
    np.testing.assert_allclose(lines[0].get_ydata(), lines[1].get_ydata(), atol=1e-12)


# --- the shared reductions moved to foilsweep.analysis (tests/test_analysis_cubes.py); the old names stay


def test_old_names_of_the_moved_reductions_still_import():
    from foilsweep.analysis import cubes
    from foilsweep.analysis import derived as moved
    from foilsweep.figures import _common, free

    assert figures.scaling_fits is cubes.scaling_fits and free.scaling_fits is cubes.scaling_fits
    assert figures.boundary_layer_curves is cubes.boundary_layer_curves
    assert figures.boundary_layer_fits is cubes.boundary_layer_fits
    assert figures.tip_series is cubes.tip_series and figures.linear_solution is cubes.linear_solution
    for name in ("converged", "only", "values", "by_branch", "branch_names", "fmt", "state_label"):
        assert getattr(_common, name) is getattr(cubes, name), name
    for name in moved.__all__:
        assert getattr(derived, name) is getattr(moved, name), name


def test_periodiag_draws_the_band_classes_at_the_band_mu_only_when_given_a_band_cube():
    plain = figures.plot_periodiag(**cubes_for("periodiag"))
    band = band_cube()
    fig = figures.plot_periodiag(**cubes_for("periodiag"), band_cube=band)
    # mu = 1 is in panel (b) (mu >= 1); only the non-periodic classes are added, at y = mu = 1 exactly
    added = panels(fig)[1].get_lines()[len(panels(plain)[1].get_lines()) :]
    assert added and all(np.allclose(line.get_ydata(), 1.0) for line in added)
    classes = np.asarray(band["dynamics"].values)
    flags = band["dynamics"].attrs
    meanings = dict(zip(flags["flag_meanings"].split(), flags["flag_values"], strict=True))
    expected = sum(int(np.sum(classes == meanings[n])) for n in ("quasiperiodic", "chaotic", "unsettled"))
    assert sum(len(line.get_xdata()) for line in added) == expected
    assert len(panels(fig)[0].get_lines()) == len(panels(plain)[0].get_lines())  # panel (a) untouched
    lo, hi = panels(fig)[1].get_ylim()
    assert lo < 1.0 < hi


def test_FreqMu1A03_overlays_the_band_classes_only_when_given_a_band_cube():
    names = ("periodic ", "quasiperiodic ", "chaotic ", "unsettled ")

    def rows(fig):
        return [t.get_text() for t in panels(fig)[0].texts if t.get_text() in names]

    assert rows(figures.FIGURES["FreqMu1A0.3"](**cubes_for("FreqMu1A0.3"))) == []
    band = band_cube()
    fig = figures.FIGURES["FreqMu1A0.3"](**cubes_for("FreqMu1A0.3"), band_cube=band)
    assert rows(fig) == list(names)
    # one marker per classified band point (the failed one is not classified), one row per class
    ax = panels(fig)[0]
    heights = (0.97, 0.93, 0.89, 0.85)
    strip = {y: line for line in ax.get_lines() for y in heights if np.allclose(line.get_ydata(), y)}
    assert sum(len(line.get_xdata()) for line in strip.values()) == band.sizes["B"] - 1
    assert len(strip[0.89].get_xdata()) == 10  # chaotic: 0.35 ... 0.40 without the P5


def test_bandstaircase_marks_the_windows_the_paper_states_and_the_crossings():
    fig = figures.FIGURES["bandstaircase"](cube=band_cube())
    lam, rot, cls = panels(fig)
    texts = [t.get_text() for t in rot.texts]
    assert {"1/5", "7/10", "5/7", "10/13"} <= set(texts)  # windows and the paper's P13 as 10/13
    assert any("paper: asym P13" == t.get_text() for t in cls.texts)
    assert any(
        line.get_linestyle() == ":" and line.get_xdata()[0] == pytest.approx(0.4975) for line in cls.lines
    )


def test_bandstaircase_draws_a_fine_cube_only_when_given_one():
    plain = figures.FIGURES["bandstaircase"](cube=band_cube())
    fine = band_cube().sel(B=slice(0.36, 0.40))
    both = figures.FIGURES["bandstaircase"](cube=band_cube(), fine_cube=fine)
    assert "points at" not in plain.get_suptitle() and f"+ {fine.sizes['B']} points at" in both.get_suptitle()
    small = [line for line in panels(both)[1].get_lines() if line.get_markersize() == 1.6]
    assert sum(len(line.get_xdata()) for line in small) == fine.sizes["B"]
