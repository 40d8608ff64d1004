"""Tests of foilsweep.analysis.edges (issue 12): the reductions behind pinnedscaling, pitchmap and
pinnedresonance, each on a synthetic cube whose answer is known by construction."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from foilsweep import linear
from foilsweep.analysis import edges
from test_figures import make_cube, pitch_cube


def _free_cube(mu_t, speed, power, B=(1.0, 10.0)):
    cube = make_cube(0.1, list(B), list(mu_t), mu_f=[0.01], base="free")
    shape = cube["speed"].shape
    cube["speed"] = (
        cube["speed"].dims,
        np.broadcast_to(np.asarray(speed, float)[None, None, :, None], shape),
    )
    cube["mean_power"] = (
        cube["speed"].dims,
        np.broadcast_to(np.asarray(power, float)[None, None, :, None], shape),
    )
    return cube


def test_edge_scaling_fits_recover_the_exponents_over_the_range():
    mu_t = np.geomspace(1, 1e4, 17)
    # a clamp-like law above mu_t = 100 and something else below it, which the range must exclude
    speed = np.where(mu_t >= 100, 2.0 * mu_t**0.25, 1e-3 * mu_t)
    power = np.where(mu_t >= 100, 0.5 * mu_t ** (5 / 12), 1.0)
    fits = edges.edge_scaling_fits(_free_cube(mu_t, speed, power), mu_t_min=100.0)
    for b in (1.0, 10.0):
        assert fits[b]["speed"]["exponent"] == pytest.approx(0.25, abs=1e-9)
        assert fits[b]["power"]["exponent"] == pytest.approx(5 / 12, abs=1e-9)
        assert fits[b]["efficiency"]["exponent"] == pytest.approx(0.25 - 5 / 12, abs=1e-9)
        assert fits[b]["speed"]["points"] == 9


def test_efficiency_is_nan_at_failed_points_and_non_positive_power():
    mu_t = [1.0, 10.0, 100.0]
    cube = _free_cube(mu_t, [1.0, 2.0, 3.0], [0.0, 1.0, 2.0])
    cube["status"][0, 1, 2, 0] = 2  # B = 10, mu_t = 100 failed
    eff = edges.efficiency(cube).isel(A=0, mu_f=0)
    assert np.isnan(eff.sel(B=1.0, mu_t=1.0))  # P = 0
    assert float(eff.sel(B=1.0, mu_t=100.0)) == pytest.approx(1.5)
    assert np.isnan(eff.sel(B=10.0, mu_t=100.0))
    assert eff.attrs["units"] == "1" and "efficiency" in eff.attrs["long_name"]


def _layer_cube(mu_t, width_exponent=-1 / 3, n=256):
    """Shapes whose curvature rises from 0 at the edge over a width 0.3 mu_t^width_exponent and then stays
    at 0.2 sin(phase): the pinned layer of docs/leading_edge.md, drawn by hand."""
    cube = make_cube(0.1, 10.0, list(mu_t), mu_f=[0.01], base="free", n=n)
    s = cube["s"].values
    phases = cube["phase"].values
    ds = s[1] - s[0]
    xs, ys = [], []
    for m in mu_t:
        width = 0.3 * m**width_exponent
        per_phase_x, per_phase_y = [], []
        for ph in phases:
            kappa = 0.2 * np.sin(2 * np.pi * ph + 0.3) * np.tanh(s / width) ** 2
            theta = 0.05 + np.concatenate([[0.0], np.cumsum((kappa[1:] + kappa[:-1]) / 2 * ds)])
            x = np.concatenate([[0.0], np.cumsum((np.cos(theta[1:]) + np.cos(theta[:-1])) / 2 * ds)])
            y = np.concatenate([[0.0], np.cumsum((np.sin(theta[1:]) + np.sin(theta[:-1])) / 2 * ds)])
            per_phase_x.append(x)
            per_phase_y.append(y)
        xs.append(per_phase_x)
        ys.append(per_phase_y)
    dims = cube["shape_x"].dims
    shape = cube["shape_x"].shape
    cube["shape_x"] = (dims, np.asarray(xs).reshape(shape))
    cube["shape_y"] = (dims, np.asarray(ys).reshape(shape))
    return cube


def test_pinned_layer_width_exponent_and_collapse():
    mu_t = [10.0, 100.0, 1000.0, 10000.0]
    profiles = edges.pinned_layer_profiles(_layer_cube(mu_t))
    assert [p["mu_t"] for p in profiles] == mu_t
    fits = edges.pinned_layer_fits(profiles)
    assert fits["width_exponent"]["exponent"] == pytest.approx(-1 / 3, abs=0.03)
    assert fits["curvature_exponent"]["exponent"] == pytest.approx(0.0, abs=0.02)
    # on x mu_t^(1/3) the curvature envelopes are one curve; on x they are not
    assert fits["collapse_scaled"] < 0.2 * fits["collapse_raw"]
    # the thin-layer subset: (B / mu_t)^(1/3) <= thin; at B = 10 and thin 0.1 only mu_t = 1e4 qualifies
    assert fits["thin"] is None
    thin = edges.pinned_layer_fits(profiles, thin=0.5)["thin"]
    assert thin["mu_t"] == [100.0, 1000.0, 10000.0]
    assert thin["width_exponent"]["exponent"] == pytest.approx(-1 / 3, abs=0.03)
    # a layer that does not thin: width exponent 0, and the predicted coordinate no longer collapses
    wide = edges.pinned_layer_fits(edges.pinned_layer_profiles(_layer_cube(mu_t, width_exponent=0.0)))
    assert wide["width_exponent"]["exponent"] == pytest.approx(0.0, abs=0.03)
    assert wide["collapse_scaled"] > wide["collapse_raw"]


def test_pitch_summary_finds_the_constructed_optimum_and_the_exponents():
    summary = edges.pitch_summary(pitch_cube())
    for m in (100.0, 1000.0):
        best = summary["by_mu_t"][m]
        assert best["pitch"] == pytest.approx(0.3) and best["pitch_phase"] == pytest.approx(-np.pi / 2)
        # efficiency there: (1 + 2) / (1 + 1) times mu_t^(1/4 - 5/12); at pitch 0 the bump is ~0
        assert best["gain"] == pytest.approx(1.5, rel=0.02)
    assert summary["power_exponent_zero"] == pytest.approx(5 / 12, abs=1e-9)
    assert summary["power_exponent_best"] == pytest.approx(5 / 12, abs=1e-9)
    assert summary["speed_exponent_best"] == pytest.approx(0.25, abs=1e-9)
    assert summary["wrap_mismatch"] == pytest.approx(0.0, abs=1e-12)  # -pi and pi: the same motion


def test_pitch_summary_reports_a_map_whose_phase_ends_disagree():
    cube = pitch_cube()
    cube["speed"][{"pitch_phase": -1}] = cube["speed"][{"pitch_phase": -1}] * 1.1
    assert edges.pitch_summary(cube)["wrap_mismatch"] == pytest.approx(0.1, rel=1e-6)


def test_pinned_resonance_peaks_of_the_linear_response_sit_on_the_linear_B():
    # the frictionless pinned response itself, with a little damping so the peaks are finite: the peaks
    # must land on tan b = tanh b within the grid's resolution
    B = np.geomspace(0.002, 3.0, 160)
    cube = make_cube([0.01], B, 0.1)
    response = np.minimum(linear.forced_tip_amplitude(1.0, B, "pinned"), 50.0)
    cube["amplitude"] = (cube["amplitude"].dims, 0.01 * response[None, :, None])
    peaks = edges.pinned_resonance_peaks(cube)
    rows = peaks[0.01]
    assert peaks["with_heave"][0.01] < 0.1  # the bending response crosses A_v = A only in passing
    assert [r["mode"] for r in rows] == [1, 2, 3]
    for r in rows:
        assert r["B"] is not None and abs(r["shift"]) < 0.05, r
    # no resonance in the data: every shift is missing, not invented
    cube["amplitude"] = (cube["amplitude"].dims, np.full(cube["amplitude"].shape, 0.005))
    assert all(r["B"] is None for r in edges.pinned_resonance_peaks(cube)[0.01])
    # a foil turned along the heave: its free end moves with the heave at every B
    cube["amplitude"] = (cube["amplitude"].dims, np.full(cube["amplitude"].shape, 0.01))
    assert edges.pinned_resonance_peaks(cube)["with_heave"][0.01] == 1.0


def test_local_slopes_of_a_power_law():
    mu_t = np.geomspace(1, 1000, 7)
    mid, slope = edges.local_slopes(mu_t, 3 * mu_t**0.4)
    np.testing.assert_allclose(slope, 0.4)
    np.testing.assert_allclose(mid, np.sqrt(mu_t[1:] * mu_t[:-1]))
    assert edges.local_slopes([1.0], [1.0])[1].size == 0


def test_only_refuses_a_cube_with_several_A_for_the_pitch_map():
    cube = xr.concat([pitch_cube(), pitch_cube().assign_coords(A=[0.2])], dim="A", data_vars="all")
    with pytest.raises(ValueError, match="A"):
        edges.pitch_summary(cube)
