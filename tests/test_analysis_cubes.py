"""Tests of foilsweep.analysis.cubes, .derived and .paper: reading cubes, CF flag decoding, the reductions
behind figures and fits, and the paper's values (moved here from tests/test_figures.py with the code)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from foilsweep.analysis import cubes, derived, paper
from test_figures import cubes_for, make_cube

ROOT = Path(__file__).resolve().parents[1]


def test_converged_reads_the_flag_encoding():
    cube = make_cube(0.1, [1.0, 2.0], 1.0, failed=[(0, 1, 0)])
    assert cubes.converged(cube).values.tolist() == [[[True], [False]]]


# --- the total reductions (moved from figures/derived.py) ------------------------------------------------


def test_amplitude_spectrum_of_a_sine():
    t = np.arange(400) / 40
    f, amp = derived.amplitude_spectrum(t, 0.3 * np.sin(2 * np.pi * 2.0 * t) + 1.0)
    assert f[np.argmax(amp)] == pytest.approx(2.0)
    assert amp.max() == pytest.approx(0.3, rel=1e-6)
    # t from 0 to 10 inclusive (the first phase repeated at the end): no leakage either
    t = np.arange(401) / 40
    f, amp = derived.amplitude_spectrum(t, np.sin(2 * np.pi * t))
    assert np.sort(amp)[-2] < 1e-12


def test_powerlaw_fit_recovers_exponent_and_covers_it():
    rng = np.random.default_rng(1)
    x = np.geomspace(1, 1000, 12)
    y = 2.0 * x**0.25 * np.exp(0.02 * rng.standard_normal(x.size))
    fit = derived.powerlaw_fit(x, y)
    assert fit["exponent"] == pytest.approx(0.25, abs=0.02)
    assert fit["interval"][0] < 0.25 < fit["interval"][1]
    assert fit["points"] == 12
    assert np.isnan(derived.powerlaw_fit([1.0], [1.0])["exponent"])


def test_log_peaks_refines_between_grid_points():
    B = np.geomspace(0.5, 20, 15)
    amp = 1 / (np.log(B / 3.19) ** 2 + 0.05)
    peaks = derived.log_peaks(B, amp)
    assert len(peaks) == 1 and not peaks[0]["edge"]
    assert peaks[0]["B"] == pytest.approx(3.19, rel=0.05)
    edge = derived.log_peaks(B, B)
    assert edge[0]["edge"] and edge[0]["B"] == pytest.approx(20)
    assert derived.nearest_peak(peaks, 3.0)["B"] == peaks[0]["B"]
    assert derived.nearest_peak(peaks, 0.08) is None


def test_x_derivatives_of_a_curved_shape():
    s = np.linspace(0, 1, 129)
    theta = 0.2 * np.sin(np.pi * s)  # a gently bent body at uniform arclength
    x = np.concatenate([[0.0], np.cumsum((np.cos(theta[1:]) + np.cos(theta[:-1])) / 2 * np.diff(s))])
    y = np.concatenate([[0.0], np.cumsum((np.sin(theta[1:]) + np.sin(theta[:-1])) / 2 * np.diff(s))])
    d = derived.x_derivatives(s, x, y)
    np.testing.assert_allclose(d[1], np.tan(theta), atol=1e-4)
    with pytest.raises(ValueError):
        derived.x_derivatives(s, np.zeros_like(s), s)  # vertical body: y is not a function of x


def test_collapse_spread():
    xi = np.linspace(0, 3, 50)
    same = [(xi, np.sin(xi)), (xi, np.sin(xi))]
    assert derived.collapse_spread(same, 2.0) == pytest.approx(0.0, abs=1e-12)
    apart = [(xi, np.sin(xi)), (xi, 2 * np.sin(xi))]
    assert derived.collapse_spread(apart, 2.0) > 0.2
    assert np.isnan(derived.collapse_spread(same[:1], 2.0))


def test_scaling_and_boundary_layer_fits_on_synthetic_laws():
    cube = cubes_for("mutscaling")["cube"]
    fits = cubes.scaling_fits(cube, mu_t_min=10)
    assert fits[10.0]["speed"]["exponent"] == pytest.approx(0.25, abs=1e-9)
    narrow = cubes.scaling_fits(cube, mu_t_min=30, mu_t_max=300)
    assert narrow[10.0]["speed"]["points"] == 3 and narrow[10.0]["speed"]["exponent"] == pytest.approx(0.25)
    assert fits[10.0]["power"]["exponent"] == pytest.approx(5 / 12, abs=1e-9)
    curves = cubes.boundary_layer_curves(cubes_for("boundarylayer")["cube"])
    assert len(curves) == 4
    numbers = cubes.boundary_layer_fits(curves)
    assert np.isfinite(numbers["collapse_slope_scaled"]) and np.isfinite(
        numbers["slope_exponent"]["exponent"]
    )


# --- CF flags: decoded only through flag_values / flag_meanings -------------------------------------------


def _permuted(cube: xr.Dataset) -> xr.Dataset:
    """The same cube with its status stored under permuted codes (same meanings): converged is 0 here, the
    code of *pending* in a sweep cube, so a decoder that guesses (status == 1, or == 0) fails."""
    cube = cube.copy()
    recode = {0: 7, 1: 0, 2: 1}  # pending -> 7, converged -> 0, failed -> 1
    status = np.vectorize(recode.get)(cube["status"].values).astype("int8")
    attrs = {"flag_values": [1, 7, 0], "flag_meanings": "failed pending converged"}
    cube["status"] = (cube["status"].dims, status, attrs)
    return cube


def _with_settled(cube: xr.Dataset, flags, run, codes=(0, 1, 2)) -> xr.Dataset:
    """``cube`` with a settled flag (codes of not_settled, settled, not_judged) and periods_run."""
    dims, shape = cube["status"].dims, cube["status"].shape
    cube = cube.copy()
    attrs = {"flag_values": list(codes), "flag_meanings": "not_settled settled not_judged"}
    cube["settled"] = (dims, np.asarray(flags, dtype="int8").reshape(shape), attrs)
    cube["periods_run"] = (dims, np.asarray(run, dtype=float).reshape(shape))
    return cube


def test_converged_decodes_a_permuted_flag_encoding():
    cube = make_cube(0.1, [1.0, 2.0, 3.0], 1.0, failed=[(0, 1, 0)])
    permuted = _permuted(cube)
    assert permuted["status"].values.ravel().tolist() == [0, 1, 0]
    assert cubes.converged(permuted).values.tolist() == cubes.converged(cube).values.tolist()
    assert cubes.converged(permuted).values.tolist() == [[[True], [False], [True]]]
    assert cubes.status_counts(permuted) == {"failed": 1, "pending": 0, "converged": 2}
    assert cubes.status_counts(cube) == {"pending": 0, "converged": 2, "failed": 1}


def test_a_variable_without_flag_attributes_is_refused_by_name():
    cube = make_cube(0.1, [1.0, 2.0], 1.0)
    cube["status"].attrs = {}
    with pytest.raises(ValueError, match="'status' has no flag_values / flag_meanings"):
        cubes.converged(cube)
    with pytest.raises(ValueError, match="'status'"):
        cubes.status_counts(cube)
    with pytest.raises(ValueError, match="no 'status' variable"):
        cubes.converged(cube.drop_vars("status"))
    flagged = _with_settled(make_cube(0.1, [1.0, 2.0], 1.0), [1, 0], [5, 12])
    flagged["settled"].attrs.pop("flag_values")
    with pytest.raises(ValueError, match="'settled' has no flag_values"):
        cubes.settled_summary(flagged)
    with pytest.raises(ValueError, match="no flag meaning 'done'"):
        cubes.flag_mask(make_cube(0.1, 1.0, 1.0)["status"], "done")


def test_settled_summary_over_the_converged_points():
    # four points, the third failed: settled, not settled, (failed), not judged; a cap of 12 periods
    cube = make_cube(0.1, [1.0, 2.0, 3.0, 4.0], 1.0, failed=[(0, 2, 0)], periods=12)
    summary = cubes.settled_summary(_with_settled(cube, [1, 0, 1, 2], [5.0, 12.0, 3.0, 12.0]))
    assert summary == {
        "converged": 3,
        "not_settled": 1,
        "settled": 1,
        "not_judged": 1,
        "judged": 2,
        "periods_run": 29.0,
        "mean_periods_run": pytest.approx(29.0 / 3),
        "periods_cap": 36.0,
        "stopped_early": 1,
    }
    # the same flags under other codes, and the status permuted too, give the same summary
    recoded = _with_settled(cube, [5, 9, 5, 0], [5.0, 12.0, 3.0, 12.0], codes=(9, 5, 0))
    assert cubes.settled_summary(_permuted(recoded)) == summary
    assert cubes.settled_summary(make_cube(0.1, 1.0, 1.0)) is None


def test_under_resolved_marks_the_converged_points_above_the_threshold():
    # four points: resolved, under-resolved, under-resolved but failed (not marked), exactly at the threshold
    cube = make_cube(0.1, [1.0, 2.0, 3.0, 4.0], 1.0, failed=[(0, 2, 0)])
    limit = cubes.UNDER_RESOLVED_TURNING
    cube["max_turning"] = (cube["status"].dims, np.array([0.01, 0.5, 0.9, limit]).reshape(1, 4, 1))
    assert cubes.under_resolved(cube).values.ravel().tolist() == [False, True, False, False]
    assert cubes.under_resolved(cube, threshold=0.005).values.ravel().tolist() == [True, True, False, True]
    assert cubes.under_resolved(_permuted(cube)).values.ravel().tolist() == [False, True, False, False]
    assert cubes.under_resolved(make_cube(0.1, 1.0, 1.0)) is None  # a cube from before max_turning


def test_settled_share_in_the_figure_titles_reads_the_summary():
    from foilsweep.figures import fixed

    cube = make_cube(0.1, [1.0, 2.0, 3.0, 4.0], 1.0, failed=[(0, 2, 0)], periods=12)
    assert fixed._settled_share(_with_settled(cube, [1, 0, 1, 2], [5.0, 12.0, 3.0, 12.0])) == "1 of 3 points"
    assert fixed._settled_share(_with_settled(cube, [1, 0, 1, 2], [12.0] * 4)) == ""
    assert fixed._settled_share(cube) == ""


def test_point_state_and_label():
    point = make_cube(0.3, [0.5, 0.6], 1.0).isel(A=0, mu_t=0, B=0)
    period, symmetric = cubes.point_state(point)
    assert period == int(point["period"].values) and (symmetric is None) == (period == 0)
    assert cubes.state_label(0, None) == "non-periodic" and cubes.state_label(13, False) == "asym P13"


# --- the paper's values: one module, consistent with claims.yaml -------------------------------------------


def _claims() -> dict:
    return yaml.safe_load((ROOT / "workflows" / "report" / "claims.yaml").read_text())


def _claims_text() -> dict[str, str]:
    return {label: " ".join(" ".join(map(str, entry.values())).split()) for label, entry in _claims().items()}


def test_claims_yaml_states_the_paper_module_values():
    text = _claims_text()
    checked = 0
    for name, claim in paper.CLAIMS.items():
        for label, phrase in claim.phrases():
            assert label in text, (name, label)
            assert phrase in text[label], f"{name}: claims.yaml {label} does not say {phrase!r}"
            checked += 1
    assert checked >= 15


def test_a_changed_value_would_fail_the_claims_check():
    changed = paper.Claim(1 / 5, "x", "y", stated=(("mutscaling", "-u ~ mu_t^({:frac})"),))
    label, phrase = changed.phrases()[0]
    assert phrase == "-u ~ mu_t^(1/5)" and phrase not in _claims_text()[label]


def test_every_claim_says_where_the_paper_states_it():
    labels = set(_claims())
    for name, claim in paper.CLAIMS.items():
        assert re.search(r"(fig:|eq:|Sec\. \d|Appendix [AB])", claim.where), name
        for cited in re.findall(r"fig:([A-Za-z0-9.]*[A-Za-z0-9])", claim.where):
            assert cited in labels, (name, cited)
        if claim.check in ("within", "within_relative"):
            assert claim.tolerance is not None and claim.tolerance > 0, name


def test_orbit_text_lists_the_orbit_states_in_order():
    states = [paper.ORBIT_STATES[b] for b in sorted(paper.ORBIT_STATES, reverse=True)]
    assert paper.ORBIT_MATCHES.text == ", ".join(cubes.state_label(*s) for s in states)
    assert paper.ORBIT_MATCHES.value == len(states) == 10


def test_the_analysis_modules_read_their_exponents_from_paper():
    from foilsweep import analysis

    assert analysis.PAPER_SCALING == {"speed": 0.25, "power": 5 / 12}
    assert analysis.PAPER_EXPONENTS == (1 / 3, 1 / 4, -3 / 4)
    assert (cubes.LAYER_X_SCALE, cubes.LAYER_SLOPE_SCALE, cubes.LAYER_FOURTH_SCALE) == (1 / 3, 0.25, -0.75)
    assert (
        paper.fraction(5 / 12) == "5/12" and paper.fraction(-1 / 3) == "-1/3" and paper.fraction(3.0) == "3"
    )
